/* bench.c - `make bench`: figures for the reference scene, one per line as
 *     bench: NAME VALUE UNIT
 * Instruction counts come from valgrind's callgrind, which counts instructions exactly: a run
 * of 11 frames minus a run of 1 frame, divided by 10, so set-up (mesh generation, process
 * start) cancels. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "image.h"
#include "linksim.h"
#include "meshload.h"
#include "scanshade/panel.h"
#include "scanshade/wire.h"
#include "scene.h"
#include <math.h>
#include <time.h>

static const char *const mode_name[3] = {"flat", "gouraud", "phong"};

static int null_row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    (void)u, (void)y, (void)px, (void)w;
    return 0;
}

/* Renders `frames` frames of the reference scene; returns the last frame's stats. */
static int render_frames(shade_shading mode, int frames, shade_stats *st, size_t *worst, size_t *measured)
{
    host_scene hs;
    /* mode 3: Phong with a specular term, ks 0.5 and shininess 32 */
    if (!scene_reference(&hs, mode == 3 ? SHADE_PHONG : mode))
        return -1;
    if (mode == 3) {
        hs.objects[0].material.specular = SHADE_ONE_Q16 / 2;
        hs.objects[0].material.shininess = 32;
    }
    shade_work_dims d;
    shade_scene_dims(&hs.scene, 320, 240, SHADE_RGB565, &d);
    *worst = shade_work_size(&d);
    const shade_sink sink = {NULL, NULL, null_row, NULL};
    const shade_target t = {320, 240, SHADE_RGB565, &sink};
    /* the frames render in exactly the work area shade_measure asks for */
    int rc = shade_measure(&hs.scene, &t, measured) == SHADE_OK ? 0 : -1;
    void *work = rc == 0 ? aligned_alloc(8, (*measured + 7) & ~(size_t)7) : NULL;
    rc = work ? 0 : -1;
    for (int i = 0; i < frames && rc == 0; i++)
        rc = shade_render(&hs.scene, &t, work, *measured, st) == SHADE_OK ? 0 : -1;
    free(work);
    scene_free(&hs);
    return rc;
}

/* Instructions of `self --child MODE FRAMES` under callgrind, or -1. */
static long long callgrind(const char *self, int mode, int frames)
{
    char out[64], cmd[1024];
    snprintf(out, sizeof out, "/tmp/scanshade-cg.%d.%d.%d", (int)getpid(), mode, frames);
    snprintf(cmd, sizeof cmd,
             "valgrind --tool=callgrind --callgrind-out-file=%s %s --child %d %d >/dev/null 2>&1",
             out, self, mode, frames);
    if (system(cmd) != 0)
        return -1;
    FILE *f = fopen(out, "r");
    if (!f)
        return -1;
    char line[512];
    long long total = -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "summary: %lld", &total) == 1 || sscanf(line, "totals: %lld", &total) == 1)
            break;
    fclose(f);
    remove(out);
    return total;
}

/* ---- wire figures ------------------------------------------------------------------------ */

typedef struct counter { uint64_t bytes; uint8_t *keep; size_t n, cap; } counter;

static int count_write(void *u, const uint8_t *p, size_t n)
{
    counter *c = u;
    c->bytes += n;
    if (c->keep) {
        if (c->n + n > c->cap) {
            c->cap = 2 * (c->n + n);
            c->keep = realloc(c->keep, c->cap);
        }
        memcpy(c->keep + c->n, p, n);
        c->n += n;
    }
    return 0;
}

/* Bytes on the wire for one frame of a scene (one-way, with the HELLO and start-up byte). */
static uint64_t wire_bytes(host_scene *hs, uint16_t w, uint16_t h, shade_format f, uint8_t encoding, counter *keep)
{
    static uint8_t txmem[2048];
    counter local = {0, NULL, 0, 0};
    counter *c = keep ? keep : &local;
    const uint64_t before = c->bytes;
    shade_wire_tx tx;
    const shade_wire_tx_config wire = {.write = count_write, .user = c, .max_packet = 1024,
                                       .mode = SHADE_WIRE_ONE_WAY, .encoding = encoding};
    shade_wire_tx_init(&tx, &wire, txmem, sizeof txmem);
    shade_wire_tx_hello(&tx, w, h, f);
    const shade_sink sink = shade_wire_sink(&tx);
    shade_work_dims d;
    shade_scene_dims(&hs->scene, w, h, f, &d);
    void *work = aligned_alloc(8, (shade_work_size(&d) + 7) & ~(size_t)7);
    const shade_target t = {w, h, f, &sink};
    shade_render(&hs->scene, &t, work, shade_work_size(&d), NULL);
    free(work);
    return c->bytes - before;
}

static void wire_figures(void)
{
    static const char *const fmt_name[4] = {"", "gray8", "rgb565", "rgb888"};
    for (int sc = 0; sc < 2; sc++)
        for (int m = 0; m < 3; m++)
            for (int f = 1; f <= 3; f++) {
                host_scene hs;
                if (sc == 0 ? !scene_demo(&hs, (shade_shading)m, 320, 240) : !scene_reference(&hs, (shade_shading)m))
                    return;
                const uint64_t raw = wire_bytes(&hs, 320, 240, (shade_format)f, SHADE_WIRE_RAW, NULL);
                const uint64_t delta = wire_bytes(&hs, 320, 240, (shade_format)f, SHADE_WIRE_DELTA, NULL);
                const char *scene = sc == 0 ? "demo" : "sphere";
                printf("bench: wire_%s_%s_%s_raw %llu bytes\n", scene, mode_name[m], fmt_name[f], (unsigned long long)raw);
                printf("bench: wire_%s_%s_%s_delta %llu bytes (%.1f%% of raw pixels %u)\n", scene, mode_name[m],
                       fmt_name[f], (unsigned long long)delta, 100.0 * (double)delta / (320.0 * 240 * shade_format_bytes((shade_format)f)),
                       320u * 240u * shade_format_bytes((shade_format)f));
                if (f == 2) {
                    const int bauds[3] = {115200, 921600, 2000000};
                    for (int b = 0; b < 3; b++)
                        printf("bench: wire_%s_%s_rgb565_frame_time_at_%d %.3f s raw, %.3f s delta (8N1)\n",
                               scene, mode_name[m], bauds[b], (double)raw * 10 / bauds[b], (double)delta * 10 / bauds[b]);
                }
                scene_free(&hs);
            }
}

/* Reliable mode on the simulated link (host/linksim.c): 12 demo frames, 921600 baud, 1 ms
 * latency each way, window 32, 50 ms timeout, every fault kind both ways. */
static void reliable_figures(void)
{
    uint8_t *frames[3];
    for (int m = 0; m < 3; m++) {
        host_scene hs;
        host_image img = {0};
        frames[m] = NULL;
        if (!scene_demo(&hs, (shade_shading)m, 320, 240))
            return;
        shade_work_dims d;
        shade_scene_dims(&hs.scene, 320, 240, SHADE_RGB565, &d);
        void *work = aligned_alloc(8, (shade_work_size(&d) + 7) & ~(size_t)7);
        const shade_sink sink = image_sink(&img);
        const shade_target t = {320, 240, SHADE_RGB565, &sink};
        shade_render(&hs.scene, &t, work, shade_work_size(&d), NULL);
        free(work);
        frames[m] = img.pixels; /* kept; the image struct itself is not needed */
        scene_free(&hs);
    }
    const uint8_t *const px[3] = {frames[0], frames[1], frames[2]};
    const double rates[3] = {0, 1e-3, 1e-2}, target[3] = {1, 2, 10};
    double clean = 0;
    for (int i = 0; i < 3; i++) {
        int exact;
        shade_wire_tx_stats st;
        const double t = linksim_run(921600, 0.001, rates[i], 0, 4242, px, 3, 12, 320, 240, 32, 50, &exact, &st);
        if (i == 0)
            clean = t;
        printf("bench: wire_reliable_faults_%.0e %.3f s for 12 frames, %.2fx clean (target <= %.0fx), %d/12 bit-exact, "
               "%u packets, %u resent, %u timeouts (simulated 921600 baud, 1 ms latency)\n",
               rates[i], t, clean > 0 ? t / clean : 0, target[i], exact, st.packets, st.resent_packets, st.timeouts);
    }
    for (int m = 0; m < 3; m++)
        free(frames[m]);
}

static void on_nothing(void *u, const shade_wire_event *ev) { (void)u, (void)ev; }

/* A stream of the three demo frames, delta-coded, fed to the decoder `times` times. */
static double decode_stream(int times, uint64_t *bytes)
{
    counter c = {0, malloc(1 << 16), 0, 1 << 16};
    for (int m = 0; m < 3; m++) {
        host_scene hs;
        scene_demo(&hs, (shade_shading)m, 320, 240);
        wire_bytes(&hs, 320, 240, SHADE_RGB565, SHADE_WIRE_DELTA, &c);
        scene_free(&hs);
    }
    void *mem = malloc(shade_wire_rx_size(1024, 320, 240));
    shade_wire_rx rx;
    const shade_wire_rx_config wire = {.max_packet = 1024, .max_width = 320, .max_height = 240, .on_event = on_nothing};
    shade_wire_rx_init(&rx, &wire, mem, shade_wire_rx_size(1024, 320, 240));
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int i = 0; i < times; i++)
        shade_wire_rx_feed(&rx, c.keep, c.n);
    clock_gettime(CLOCK_MONOTONIC, &b);
    *bytes = (uint64_t)c.n * (uint64_t)times;
    free(mem);
    free(c.keep);
    return (double)(b.tv_sec - a.tv_sec) + (double)(b.tv_nsec - a.tv_nsec) / 1e9;
}

/* ---- real meshes ------------------------------------------------------------------------ */

/* The model fitted to [-1, 1], seen from (0, 1, 4.8) as scanshade render shows it. */
static int model_scene(host_scene *hs, host_mesh *m, const char *path, shade_shading mode, uint16_t w, uint16_t h)
{
    char err[600];
    const mesh_options opt = {0, 0, 0};
    if (mesh_load(path, &opt, m, NULL, err, sizeof err) != 0 || !scene_demo(hs, mode, w, h))
        return -1;
    hs->objects[0].mesh = &m->mesh;
    hs->objects[0].model = shade_transform_identity();
    hs->objects[0].model.rot = shade_mat3_rotate(1, 3000);
    hs->scene.object_count = 1;
    shade_look_at(&hs->scene.camera.view, (shade_vec3){0, SHADE_ONE_Q16, 48 * SHADE_ONE_Q16 / 10},
                  (shade_vec3){0, 0, 0}, (shade_vec3){0, SHADE_ONE_Q16, 0});
    return 0;
}

static int render_model(const char *path, shade_shading mode, uint16_t w, uint16_t h, int frames, shade_stats *st,
                        size_t *measured)
{
    host_scene hs;
    host_mesh m;
    if (model_scene(&hs, &m, path, mode, w, h))
        return -1;
    const shade_sink sink = {NULL, NULL, null_row, NULL};
    const shade_target t = {w, h, SHADE_RGB565, &sink};
    int rc = shade_measure(&hs.scene, &t, measured) == SHADE_OK ? 0 : -1;
    void *work = rc == 0 ? aligned_alloc(8, (*measured + 7) & ~(size_t)7) : NULL;
    rc = work ? 0 : -1;
    for (int i = 0; i < frames && rc == 0; i++)
        rc = shade_render(&hs.scene, &t, work, *measured, st) == SHADE_OK ? 0 : -1;
    free(work);
    scene_free(&hs);
    shapes_free(&m);
    return rc;
}

static long long callgrind_cmd(const char *args)
{
    char out[64], cmd[2048];
    snprintf(out, sizeof out, "/tmp/scanshade-cgm.%d", (int)getpid());
    snprintf(cmd, sizeof cmd, "valgrind --tool=callgrind --callgrind-out-file=%s %s >/dev/null 2>&1", out, args);
    long long total = -1;
    FILE *f = system(cmd) == 0 ? fopen(out, "r") : NULL;
    char line[512];
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "summary: %lld", &total) == 1)
            break;
    if (f)
        fclose(f);
    remove(out);
    return total;
}

static void model_figures(const char *self)
{
    static const char *const models[2] = {"teapot", "stanford-bunny"};
    static const uint16_t sizes[2][2] = {{320, 240}, {1024, 768}};
    for (int k = 0; k < 2; k++) {
        char path[256];
        snprintf(path, sizeof path, "../shared/models/%s.obj", models[k]);
        FILE *probe = fopen(path, "r");
        if (!probe) {
            printf("bench: %s skipped (../shared/models/ is not here)\n", models[k]);
            continue;
        }
        fclose(probe);
        for (int sz = 0; sz < 2; sz++)
            for (int m = 0; m < 3; m++) {
                shade_stats st;
                size_t measured;
                const uint16_t w = sizes[sz][0], h = sizes[sz][1];
                if (render_model(path, (shade_shading)m, w, h, 1, &st, &measured)) {
                    printf("bench: %s render failed\n", models[k]);
                    continue;
                }
                char a1[1024], a3[1024];
                snprintf(a1, sizeof a1, "%s --child-model %s %u %u %d 1", self, path, w, h, m);
                snprintf(a3, sizeof a3, "%s --child-model %s %u %u %d 3", self, path, w, h, m);
                const long long one = callgrind_cmd(a1), three = callgrind_cmd(a3);
                const char *name = models[k];
                printf("bench: %s_%ux%u_%s_covered_pixels %u px\n", name, w, h, mode_name[m], st.pixels_covered);
                if (one > 0 && three > 0)
                    printf("bench: %s_%ux%u_%s_instructions_per_covered_pixel %.2f instr/px (3 frames - 1, / 2)%s\n",
                           name, w, h, mode_name[m], (double)(three - one) / 2.0 / st.pixels_covered,
                           m != 1 || sz != 0 ? "" : k == 0 ? " (target <= 600)" : " (target <= 2500)");
                printf("bench: %s_%ux%u_%s_work_area_measured %zu bytes (%u active records)%s\n", name, w, h,
                       mode_name[m], measured, st.edges_needed,
                       m == 1 && sz == 0 && k == 0 ? " (target <= 65536)" : "");
            }
    }
}

/* ---- firmware under QEMU ------------------------------------------------------------------ */

/* Each board's one-way image under -icount shift=0 (one guest instruction per virtual
 * nanosecond, so the ticks are exact and repeatable); the figures come from its LOG packets. */
static void firmware_figures(const char *self)
{
    static const struct { const char *board, *machine; double instr_per_tick, mhz; const char *target; } boards[] = {
        {"mps2-an385", "mps2-an385", 40.0, 25.0, "gouraud <= 100, phong <= 400"},
        {"mps2-an386", "mps2-an386", 40.0, 25.0, ""},
        {"mps2-an500", "mps2-an500", 40.0, 25.0, ""},
        {"microbit", "microbit", 62.5, 16.0, "gouraud <= 200"},
        {"sphere-m3", "mps2-an385", 40.0, 25.0, "reference sphere, Cortex-M3 code: <= 50"},
        {"sphere-m0", "mps2-an385", 40.0, 25.0, "reference sphere, Cortex-M0 code: <= 100"}};
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", self);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = 0;
    if (system("qemu-system-arm --version >/dev/null 2>&1") != 0) {
        printf("bench: firmware skipped (qemu-system-arm is not installed)\n");
        return;
    }
    for (size_t b = 0; b < sizeof boards / sizeof boards[0]; b++) {
        char cmd[8192];
        snprintf(cmd, sizeof cmd,
                 "d=$(mktemp -d); (qemu-system-arm -M %s -nographic -monitor none -semihosting -icount shift=0 "
                 "-kernel firmware/build/%s/scanshade.elf -serial unix:$d/s,server=on,wait=on >/dev/null 2>&1 &); "
                 "for i in $(seq 100); do [ -S $d/s ] && break; sleep 0.05; done; "
                 "%s/scanshade-display --connect $d/s --out $d --timeout 30 2>&1 | grep 'log:'; rm -rf $d",
                 boards[b].machine, boards[b].board, dir);
        FILE *p = popen(cmd, "r");
        char line[512];
        unsigned spin_frames = 0, spin_stack = 0;
        uint64_t spin_ticks = 0, spin_covered = 0;
        while (p && fgets(line, sizeof line, p)) {
            char board[64], mode[16];
            unsigned frame, ticks, sent, covered, bytes, resent, work, stack;
            if (sscanf(line, "log: %63s frame %u %15[a-z]: ticks %u sent in %u covered %u bytes %u resent %u work %u stack %u",
                       board, &frame, mode, &ticks, &sent, &covered, &bytes, &resent, &work, &stack) != 10)
                continue;
            if (!strcmp(mode, "spin")) { /* the turning frames after the modes: one line for all */
                spin_frames++, spin_ticks += ticks, spin_covered += covered;
                spin_stack = stack > spin_stack ? stack : spin_stack;
                continue;
            }
            printf("bench: fw_%s_%s_ticks_per_frame %u ticks (%.0f guest instructions)\n", board, mode, ticks,
                   ticks * boards[b].instr_per_tick);
            printf("bench: fw_%s_%s_ticks_per_covered_pixel %.2f ticks (%.1f instructions)%s%s%s\n", board, mode,
                   (double)ticks / covered, ticks * boards[b].instr_per_tick / covered,
                   boards[b].target[0] ? " (target: " : "", boards[b].target, boards[b].target[0] ? ")" : "");
            printf("bench: fw_%s_%s_bytes_per_frame %u bytes (render and send: %u ticks, the link's speed under QEMU)\n",
                   board, mode, bytes, sent);
            /* frames a second on the real chip at its clock, one instruction a cycle (the
             * icount figure; flash wait states and multi-cycle loads make it slower) */
            printf("bench: fw_%s_%s_fps_at_%.0f_mhz %.1f frames/s (rendering alone, 1 instruction a cycle)\n", board,
                   mode, boards[b].mhz, boards[b].mhz * 1e6 / (ticks * boards[b].instr_per_tick));
            if (frame == 3)
                printf("bench: fw_%s_work_area %u bytes, stack high-water %u bytes\n", board, work, stack);
        }
        if (spin_frames)
            printf("bench: fw_%s_spin %u Gouraud frames of a turn: %.0f ticks a frame, %.1f instructions per covered "
                   "pixel, %.1f frames/s at %.0f MHz, stack high-water %u bytes\n",
                   boards[b].board, spin_frames, (double)spin_ticks / spin_frames,
                   (double)spin_ticks * boards[b].instr_per_tick / (double)spin_covered,
                   boards[b].mhz * 1e6 * spin_frames / ((double)spin_ticks * boards[b].instr_per_tick), boards[b].mhz,
                   spin_stack);
        if (p)
            pclose(p);
    }
}

/* The lm3s6965evb's OLED image spins its objects through SPIN_FRAMES frames onto the emulated
 * SSD0323 and logs "spin N frames in T ticks": frames a second at its 12 MHz SysTick clock
 * (an instruction a virtual nanosecond, so a tick is 1000 / 12 instructions), with the panel's
 * SPI transfers and dithering included. */
static void oled_figures(const char *dir)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd,
             "d=$(mktemp -d); (timeout 120 qemu-system-arm -M lm3s6965evb -nographic -monitor none -semihosting "
             "-icount shift=0 -kernel firmware/build/lm3s6965evb/scanshade.elf -serial unix:$d/s,server=on,wait=on "
             ">/dev/null 2>&1 & echo $! > $d/pid); for i in $(seq 100); do [ -S $d/s ] && break; sleep 0.05; done; "
             "timeout 60 %s/scanshade-display --connect $d/s --out $d --timeout 8 2>&1 | grep 'log:'; "
             "kill $(cat $d/pid) 2>/dev/null; rm -rf $d", dir);
    FILE *p = popen(cmd, "r");
    char line[512];
    while (p && fgets(line, sizeof line, p)) {
        unsigned ticks, covered, work, stack, frames, total;
        if (sscanf(line, "log: lm3s6965evb oled phong: ticks %u covered %u work %u stack %u spin %u frames in %u ticks",
                   &ticks, &covered, &work, &stack, &frames, &total) != 6 || frames == 0)
            continue;
        const double instr = (double)total / frames * (1000.0 / 12.0);
        printf("bench: fw_lm3s6965evb_oled_phong_spin %u frames, %.0f instructions a frame (render, dither, SPI)\n",
               frames, instr);
        printf("bench: fw_lm3s6965evb_oled_phong_fps_at_12_mhz %.1f frames/s (%.1f at 50 MHz; 1 instruction a cycle)\n",
               12e6 / instr, 50e6 / instr);
    }
    if (p)
        pclose(p);
}

/* ---- panel bus time ------------------------------------------------------------------------ */

typedef struct bus_count { uint64_t bytes; } bus_count;
static int bc_command(void *u, uint8_t c) { (void)c; ((bus_count *)u)->bytes++; return 0; }
static int bc_data(void *u, const uint8_t *p, uint32_t n) { (void)p; ((bus_count *)u)->bytes += n; return 0; }
static void bc_delay(void *u, uint32_t ms) { (void)u, (void)ms; }

/* Bytes on the SPI bus for one full frame through each panel driver (commands and data, the
 * init table aside), and the time they take at a stated clock: 8 bits a byte, no gaps. The
 * clocks are the ones the issue names, not the controllers' limits. */
static void panel_figures(void)
{
    static const struct { const shade_panel_desc *d; double mhz; } panels[] = {
        {&shade_panel_st7735_128x160, 8.0}, {&shade_panel_st7735_80x160, 8.0}, {&shade_panel_ili9341, 40.0},
        {&shade_panel_st7789_240x240, 40.0}, {&shade_panel_st7789_240x320, 40.0}, {&shade_panel_ssd0323, 8.0},
        {&shade_panel_ssd1306, 8.0}};
    static uint8_t row[2 * 320], page[320];
    for (size_t k = 0; k < sizeof panels / sizeof panels[0]; k++) {
        const shade_panel_desc *d = panels[k].d;
        bus_count bc = {0};
        const shade_bus bus = {&bc, bc_command, bc_data, NULL, bc_delay};
        shade_panel p;
        if (shade_panel_init(&p, d, &bus, 0, page) != SHADE_PANEL_OK) {
            printf("bench: panel_%s init failed\n", d->name);
            continue;
        }
        bc.bytes = 0;
        int bad = p.sink.begin_frame(p.sink.user, d->width, d->height, (shade_format)d->format);
        for (uint16_t y = 0; y < d->height && !bad; y++)
            bad = p.sink.write_row(p.sink.user, y, row, d->width);
        bad = bad || (p.sink.end_frame && p.sink.end_frame(p.sink.user));
        if (bad) {
            printf("bench: panel_%s frame failed\n", d->name);
            continue;
        }
        printf("bench: panel_%s_bus_bytes_per_frame %llu bytes, %.2f ms at %.0f MHz SPI (%ux%u)\n", d->name,
               (unsigned long long)bc.bytes, (double)bc.bytes * 8.0 / (panels[k].mhz * 1e3), panels[k].mhz, d->width,
               d->height);
    }
}

/* ---- the cost model ------------------------------------------------------------------------ */

static const unsigned tess[4][2] = {{8, 16}, {16, 32}, {32, 64}, {64, 128}};
static const uint16_t cm_size[2][2] = {{320, 240}, {1024, 768}};

/* Renders the sphere at tessellation t and size z `frames` times; fills the last stats. */
static int render_tess(shade_shading mode, int t, int z, int frames, shade_stats *st, uint32_t *spans)
{
    host_scene hs;
    if (!scene_reference_sphere(&hs, mode, tess[t][0], tess[t][1]))
        return -1;
    const uint16_t w = cm_size[z][0], h = cm_size[z][1];
    shade_work_dims d;
    shade_scene_dims(&hs.scene, w, h, SHADE_RGB565, &d);
    void *work = aligned_alloc(8, (shade_work_size(&d) + 7) & ~(size_t)7);
    const shade_sink sink = {NULL, NULL, null_row, NULL};
    const shade_target tg = {w, h, SHADE_RGB565, &sink};
    int rc = work ? 0 : -1;
    for (int i = 0; i < frames && rc == 0; i++)
        rc = shade_render(&hs.scene, &tg, work, shade_work_size(&d), st) == SHADE_OK ? 0 : -1;
    *spans = st->spans;
    free(work);
    scene_free(&hs);
    return rc;
}

/* Solves the 4x4 system m x = v by Gaussian elimination with partial pivoting. */
static int solve4(double m[4][4], double v[4], double x[4])
{
    for (int c = 0; c < 4; c++) {
        int p = c;
        for (int r = c + 1; r < 4; r++)
            if (fabs(m[r][c]) > fabs(m[p][c]))
                p = r;
        if (fabs(m[p][c]) < 1e-12)
            return 0;
        for (int k = 0; k < 4; k++) {
            const double t = m[c][k];
            m[c][k] = m[p][k], m[p][k] = t;
        }
        const double t = v[c];
        v[c] = v[p], v[p] = t;
        for (int r = c + 1; r < 4; r++) {
            const double f = m[r][c] / m[c][c];
            for (int k = c; k < 4; k++)
                m[r][k] -= f * m[c][k];
            v[r] -= f * v[c];
        }
    }
    for (int c = 3; c >= 0; c--) {
        double s = v[c];
        for (int k = c + 1; k < 4; k++)
            s -= m[c][k] * x[k];
        x[c] = s / m[c][c];
    }
    return 1;
}

/* instructions per frame = a (triangles submitted) + s (spans) + b (covered pixels) + c, fitted
 * by least squares over four tessellations at two sizes. */
static void cost_model(const char *self)
{
    for (int m = 0; m < 3; m++) {
        double rows[8][4], y[8];
        int n = 0;
        for (int t = 0; t < 4; t++)
            for (int z = 0; z < 2; z++) {
                shade_stats st;
                uint32_t spans;
                if (render_tess((shade_shading)m, t, z, 1, &st, &spans))
                    return;
                char a1[512], a3[512];
                snprintf(a1, sizeof a1, "%s --child-tess %d %d %d 1", self, m, t, z);
                snprintf(a3, sizeof a3, "%s --child-tess %d %d %d 3", self, m, t, z);
                const long long one = callgrind_cmd(a1), three = callgrind_cmd(a3);
                if (one < 0 || three < 0) {
                    printf("bench: cost model unavailable (valgrind failed)\n");
                    return;
                }
                const double tris = (double)st.polygons_drawn + st.polygons_culled + st.polygons_skipped;
                rows[n][0] = tris, rows[n][1] = spans, rows[n][2] = st.pixels_covered, rows[n][3] = 1;
                y[n++] = (double)(three - one) / 2.0;
            }
        double mm[4][4] = {{0}}, v[4] = {0}, x[4] = {0};
        for (int i = 0; i < n; i++)
            for (int j = 0; j < 4; j++) {
                v[j] += rows[i][j] * y[i];
                for (int k = 0; k < 4; k++)
                    mm[j][k] += rows[i][j] * rows[i][k];
            }
        if (!solve4(mm, v, x))
            continue;
        double worst = 0;
        for (int i = 0; i < n; i++) {
            const double fit = x[0] * rows[i][0] + x[1] * rows[i][1] + x[2] * rows[i][2] + x[3];
            worst = fmax(worst, fabs(fit - y[i]) / y[i]);
        }
        printf("bench: cost_model_%s a %.0f instr/triangle submitted%s, s %.1f instr/span%s, b %.2f instr/covered px%s, "
               "c %.0f; worst fit error %.1f%% over 8 frames\n",
               mode_name[m], x[0], m == 1 ? " (target <= 400)" : "", x[1], m == 1 ? " (target <= 60)" : "", x[2],
               m == 1 ? " (target <= 20)" : "", x[3], 100 * worst);
    }
}

int main(int argc, char **argv)
{
    if (argc == 7 && strcmp(argv[1], "--child-model") == 0) {
        shade_stats st;
        size_t measured;
        return render_model(argv[2], (shade_shading)atoi(argv[5]), (uint16_t)atoi(argv[3]), (uint16_t)atoi(argv[4]),
                            atoi(argv[6]), &st, &measured) ? 1 : 0;
    }
    if (argc == 6 && strcmp(argv[1], "--child-tess") == 0) {
        shade_stats st;
        uint32_t spans;
        return render_tess((shade_shading)atoi(argv[2]), atoi(argv[3]), atoi(argv[4]), atoi(argv[5]), &st, &spans) ? 1 : 0;
    }
    if (argc == 3 && strcmp(argv[1], "--child-decode") == 0) {
        uint64_t bytes;
        decode_stream(atoi(argv[2]), &bytes);
        return 0;
    }
    if (argc == 4 && strcmp(argv[1], "--child") == 0) {
        shade_stats st;
        size_t a, b;
        return render_frames((shade_shading)atoi(argv[2]), atoi(argv[3]), &st, &a, &b) ? 1 : 0;
    }
    if (argc == 2 && strcmp(argv[1], "--cost-model") == 0) { /* that alone, for measuring a change */
        cost_model(argv[0]);
        return 0;
    }
    printf("bench: scene reference-sphere-16x32 (561 vertices, 960 triangles), 320x240 RGB565\n");
    static const char *const name4[4] = {"flat", "gouraud", "phong", "phong_specular"};
    static const int target_px[4] = {30, 40, 150, 180};
    for (int m = 0; m < 4; m++) {
        shade_stats st;
        size_t worst, measured;
        if (render_frames((shade_shading)m, 1, &st, &worst, &measured)) {
            fprintf(stderr, "bench: render failed\n");
            return 1;
        }
        const long long one = callgrind(argv[0], m, 1), eleven = callgrind(argv[0], m, 11);
        printf("bench: %s_covered_pixels %u px, %u spans\n", name4[m], st.pixels_covered, st.spans);
        if (one < 0 || eleven < 0) {
            printf("bench: %s_instructions_per_frame unavailable (valgrind failed)\n", name4[m]);
        } else {
            const double per_frame = (double)(eleven - one) / 10.0;
            printf("bench: %s_instructions_per_frame %.0f instr\n", name4[m], per_frame);
            printf("bench: %s_instructions_per_covered_pixel %.2f instr/px (target <= %d)\n", name4[m],
                   per_frame / st.pixels_covered, target_px[m]);
        }
        printf("bench: %s_work_area_measured %zu bytes (%u active records at most)%s\n", name4[m], measured,
               st.edges_needed, m == 1 ? " (target <= 16384)" : "");
        printf("bench: %s_work_area_worst_case %zu bytes\n", name4[m], worst);
    }
    cost_model(argv[0]);
    wire_figures();
    reliable_figures();
    uint64_t bytes;
    const double secs = decode_stream(200, &bytes);
    printf("bench: wire_decoder_throughput %.1f MB/s (wall clock, %llu bytes of delta-coded frames)\n",
           (double)bytes / secs / 1e6, (unsigned long long)bytes);
    char out[64], cmd[1024];
    long long counts[2] = {-1, -1};
    for (int k = 0; k < 2; k++) {
        snprintf(out, sizeof out, "/tmp/scanshade-cgd.%d.%d", (int)getpid(), k);
        snprintf(cmd, sizeof cmd, "valgrind --tool=callgrind --callgrind-out-file=%s %s --child-decode %d >/dev/null 2>&1",
                 out, argv[0], k ? 11 : 1);
        FILE *f = system(cmd) == 0 ? fopen(out, "r") : NULL;
        char line[512];
        while (f && fgets(line, sizeof line, f))
            if (sscanf(line, "summary: %lld", &counts[k]) == 1)
                break;
        if (f)
            fclose(f);
        remove(out);
    }
    if (counts[0] > 0 && counts[1] > 0)
        printf("bench: wire_decoder_instructions_per_byte %.2f instr/B\n",
               (double)(counts[1] - counts[0]) / (double)(bytes / 200 * 10));
    firmware_figures(argv[0]);
    {
        char dir[4096];
        snprintf(dir, sizeof dir, "%s", argv[0]);
        char *slash = strrchr(dir, '/');
        if (slash)
            *slash = 0;
        oled_figures(dir);
    }
    panel_figures();
    model_figures(argv[0]);
    return 0;
}
