/* bench.c - `make bench`: figures for the reference scene, one per line as
 *     bench: NAME VALUE UNIT
 * Instruction counts come from valgrind's callgrind, which counts instructions exactly: a run
 * of 11 frames minus a run of 1 frame, divided by 10, so set-up (mesh generation, process
 * start) cancels. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scanshade/wire.h"
#include "scene.h"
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
    if (!scene_reference(&hs, mode))
        return -1;
    shade_work_dims d;
    shade_scene_dims(&hs.scene, 320, 240, SHADE_RGB565, &d);
    *worst = shade_work_size(&d);
    void *work = aligned_alloc(8, (*worst + 7) & ~(size_t)7);
    const shade_sink sink = {NULL, NULL, null_row, NULL};
    const shade_target t = {320, 240, SHADE_RGB565, &sink};
    int rc = work ? 0 : -1;
    for (int i = 0; i < frames && rc == 0; i++)
        rc = shade_render(&hs.scene, &t, work, *worst, st) == SHADE_OK ? 0 : -1;
    d.edges = st->edges_needed;
    *measured = shade_work_size(&d);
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
    shade_wire_tx_init(&tx, txmem, 1024, 0, SHADE_WIRE_ONE_WAY, encoding, count_write, NULL, c);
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
    shade_wire_rx_init(&rx, mem, 1024, 320, 240, on_nothing, NULL);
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

int main(int argc, char **argv)
{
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
    printf("bench: scene reference-sphere-16x32 (561 vertices, 960 triangles), 320x240 RGB565\n");
    for (int m = 0; m < 3; m++) {
        shade_stats st;
        size_t worst, measured;
        if (render_frames((shade_shading)m, 1, &st, &worst, &measured)) {
            fprintf(stderr, "bench: render failed\n");
            return 1;
        }
        const long long one = callgrind(argv[0], m, 1), eleven = callgrind(argv[0], m, 11);
        printf("bench: %s_covered_pixels %u px\n", mode_name[m], st.pixels_covered);
        if (one < 0 || eleven < 0) {
            printf("bench: %s_instructions_per_frame unavailable (valgrind failed)\n", mode_name[m]);
        } else {
            const double per_frame = (double)(eleven - one) / 10.0;
            printf("bench: %s_instructions_per_frame %.0f instr\n", mode_name[m], per_frame);
            printf("bench: %s_instructions_per_covered_pixel %.2f instr/px\n", mode_name[m],
                   per_frame / st.pixels_covered);
        }
        printf("bench: %s_work_area_measured %zu bytes (%u active edges at most)\n", mode_name[m],
               measured, st.edges_needed);
        printf("bench: %s_work_area_worst_case %zu bytes\n", mode_name[m], worst);
    }
    wire_figures();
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
    return 0;
}
