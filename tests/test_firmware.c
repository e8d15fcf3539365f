/* test_firmware.c - the firmware end to end in QEMU: each board's image runs with its UART on a
 * Unix socket, the display simulator receives the frames, and every frame must be bit-identical
 * (CRC-32 and pixels) to the same scene rendered by the host build of src/. Then the reliable
 * images with faults injected on the host side of the link. Runs when qemu-system-arm and the
 * firmware images are there (make test builds them whenever arm-none-eabi-gcc is installed);
 * otherwise it says so and fails, since CI installs both. */
#define _GNU_SOURCE
#include <libgen.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmocka.h>

#include "test_util.h"

#include "frame_util.h"
#include "scene.h"
#include "scanshade/dither.h"
#include <sys/socket.h>
#include <sys/un.h>

static char bin_dir[4096];

static pid_t spawn(char *const argv[], const char *log)
{
    const pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (log) {
            FILE *f = freopen(log, "w", stderr);
            (void)f;
            dup2(STDERR_FILENO, STDOUT_FILENO);
        }
        execvp(argv[0], argv);
        _exit(127);
    }
    return pid;
}


/* the spin every UART board's image sends after its three modes (the Makefile's FW_BOARD) */
#define FW_SPIN_FRAMES 4

typedef struct board_case { const char *machine, *dir; uint16_t w, h; int small; } board_case;

/* the MPS2 boards first, the micro:bit last */

static const board_case boards[] = {
    {"mps2-an385", "mps2-an385", 320, 240, 0},
    {"mps2-an386", "mps2-an386", 320, 240, 0},
    {"mps2-an500", "mps2-an500", 320, 240, 0},
    {"microbit", "microbit", 160, 128, 1},
};

static void run_board(const board_case *b, int reliable, const char *faults)
{
    char elf[512];
    snprintf(elf, sizeof elf, "firmware/build/%s/%s", b->dir, reliable ? "scanshade-reliable.elf" : "scanshade.elf");
    struct stat sb;
    if (stat(elf, &sb) != 0)
        fail_msg("%s is missing: make firmware builds it (needs gcc-arm-none-eabi)", elf);
    char dir[] = "/tmp/scanshade-fw-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char sock[600], serial[700], qlog[600], dlog[600], disp[4200];
    snprintf(sock, sizeof sock, "%s/uart.sock", dir);
    snprintf(serial, sizeof serial, "unix:%s,server=on,wait=on", sock);
    snprintf(qlog, sizeof qlog, "%s/qemu.log", dir);
    snprintf(dlog, sizeof dlog, "%s/display.log", dir);
    snprintf(disp, sizeof disp, "%s/scanshade-display", bin_dir);
    /* one-way runs under -icount shift=0, so they are deterministic; the reliable ones talk to
     * the host in real time, which icount would slow to a crawl */
    char *qargv[] = {"qemu-system-arm", "-M", (char *)b->machine, "-nographic", "-monitor", "none", "-semihosting",
                     "-kernel", elf, "-serial", serial, reliable ? NULL : "-icount", "shift=0", NULL};
    const pid_t qp = spawn(qargv, qlog);
    for (int i = 0; i < 500 && access(sock, F_OK) != 0; i++)
        usleep(10000);
    /* not --quiet: the LOG packets' figures (the stack high-water among them) are read below */
    char *dargv[13] = {disp, "--connect", sock, "--raw", "--timeout", "30", "--out", dir};
    int na = 8;
    if (reliable)
        dargv[na++] = "--reliable";
    if (faults) {
        dargv[na++] = "--faults";
        dargv[na++] = (char *)faults;
    }
    dargv[na] = NULL;
    const pid_t dp = spawn(dargv, dlog);
    const int ds = tu_wait_exit(dp, 120), qs = tu_wait_exit(qp, 30);
    char line[600];
    unsigned stack_used = 0;
    FILE *f = fopen(dlog, "r");
    while (f && fgets(line, sizeof line, f)) {
        if (strstr(line, "log:") || strstr(line, "summary:"))
            print_message("  %s", line);
        const char *st = strstr(line, " stack ");
        unsigned v;
        if (strstr(line, "log:") && st && sscanf(st, " stack %u", &v) == 1 && v > stack_used)
            stack_used = v;
    }
    if (f)
        fclose(f);
    /* the linker's stack guard must cover the measured high-water mark with a margin, or a
     * slightly larger .bss links and then overflows silently (an M0 has no MPU) */
    char ld[600];
    snprintf(ld, sizeof ld, "firmware/link/%s.ld", b->small ? "microbit" : "mps2");
    FILE *lf = fopen(ld, "r");
    assert_non_null(lf);
    unsigned guard_k = 0;
    while (fgets(line, sizeof line, lf))
        if (sscanf(line, "MIN_STACK = %uK;", &guard_k) == 1)
            break;
    fclose(lf);
    print_message("  %s: stack high-water %u bytes, linker guard %u bytes\n", b->machine, stack_used, guard_k * 1024);
    assert_true(stack_used > 0);
    assert_true(stack_used + 512 <= guard_k * 1024);
    print_message("%s %s%s%s: display exit %d, qemu exit %d\n", b->machine, reliable ? "reliable" : "one-way",
                  faults ? ", faults " : "", faults ? faults : "", ds, qs);
    assert_int_equal(ds, 0);
    assert_int_equal(qs, 0); /* the image ended the run through semihosting with status 0 */
    /* frames 1..3: flat, Gouraud, Phong; then FW_SPIN_FRAMES Gouraud frames of the objects
     * turned k / FW_SPIN_FRAMES of a turn about their vertical axes (firmware/main.c) */
    for (int m = 0; m < 3 + FW_SPIN_FRAMES; m++) {
        host_scene hs;
        const shade_shading mode = m < 3 ? (shade_shading)m : SHADE_GOURAUD;
        assert_true(b->small ? scene_small(&hs, mode, b->w, b->h) : scene_demo(&hs, mode, b->w, b->h));
        if (m >= 3) {
            const uint32_t k = (uint32_t)(m - 2) % FW_SPIN_FRAMES;
            const shade_mat3 yaw = shade_mat3_rotate(1, k * 65536u / FW_SPIN_FRAMES);
            for (uint8_t i = 0; i < hs.scene.object_count; i++)
                hs.objects[i].model.rot = shade_mat3_mul(&yaw, &hs.objects[i].model.rot);
        }
        host_image img = {0};
        assert_int_equal(fu_render(&hs.scene, b->w, b->h, SHADE_RGB565, &img, NULL), SHADE_OK);
        char path[700];
        snprintf(path, sizeof path, "%s/frame-%04d.raw", dir, m + 1);
        FILE *rf = fopen(path, "rb");
        assert_non_null(rf);
        const size_t n = (size_t)b->w * b->h * 2;
        uint8_t *got = malloc(n);
        assert_int_equal(fread(got, 1, n, rf), n);
        fclose(rf);
        assert_memory_equal(got, img.pixels, n); /* bit-identical to the host build */
        free(got);
        image_free(&img);
        scene_free(&hs);
    }
}

static int have_qemu(void)
{
    return system("qemu-system-arm --version >/dev/null 2>&1") == 0;
}

static void test_one_way(void **state)
{
    (void)state;
    if (!have_qemu())
        fail_msg("qemu-system-arm is not installed (Debian: qemu-system-arm; make deps installs it)");
    for (size_t i = 0; i < sizeof boards / sizeof boards[0]; i++)
        run_board(&boards[i], 0, NULL);
}

static void test_reliable_with_faults(void **state)
{
    (void)state;
    if (!have_qemu())
        fail_msg("qemu-system-arm is not installed (Debian: qemu-system-arm; make deps installs it)");
    const size_t last = sizeof boards / sizeof boards[0] - 1; /* the micro:bit */
    run_board(&boards[0], 1, NULL);
    run_board(&boards[0], 1, "1e-3");
    run_board(&boards[last], 1, "1e-3");
}

/* A reliable image whose display goes away (here: after its first frame) stops by itself
 * within a bounded time, logs why and exits non-zero through semihosting. Under -icount it
 * once retried for over ten minutes. */
static void test_reliable_gives_up(void **state)
{
    (void)state;
    if (!have_qemu())
        fail_msg("qemu-system-arm is not installed (Debian: qemu-system-arm; make deps installs it)");
    char dir[] = "/tmp/scanshade-fwgone-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char sock[600], serial[700], qlog[600], dlog[600], disp[4200];
    snprintf(sock, sizeof sock, "%s/uart.sock", dir);
    snprintf(serial, sizeof serial, "unix:%s,server=on,wait=on", sock);
    snprintf(qlog, sizeof qlog, "%s/qemu.log", dir);
    snprintf(dlog, sizeof dlog, "%s/display.log", dir);
    snprintf(disp, sizeof disp, "%s/scanshade-display", bin_dir);
    char *qargv[] = {"qemu-system-arm", "-M", "mps2-an385", "-nographic", "-monitor", "none", "-semihosting",
                     "-kernel", "firmware/build/mps2-an385/scanshade-reliable.elf", "-serial", serial,
                     "-icount", "shift=0", NULL};
    const pid_t qp = spawn(qargv, qlog);
    for (int i = 0; i < 500 && access(sock, F_OK) != 0; i++)
        usleep(10000);
    char *dargv[] = {disp, "--connect", sock, "--reliable", "--frames", "1", "--quiet", "--out", dir, NULL};
    const pid_t dp = spawn(dargv, dlog);
    const int ds = tu_wait_exit(dp, 120);
    const int qs = tu_wait_exit(qp, 180); /* bounded: the image must end by itself */
    print_message("reliable image, display gone after frame 1: display exit %d, qemu exit %d\n", ds, qs);
    assert_int_equal(ds, 0);
    assert_int_equal(qs, 7);
    char cmd[800];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static int file_has(const char *path, const char *needle)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    static char buf[65536];
    const size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    return memmem(buf, n, needle, strlen(needle)) != NULL;
}

/* The lm3s6965evb image drives QEMU's emulated SSD0323 over SSI0. After its LOG says done, the
 * monitor's screendump reads the OLED back: a 512x256 PPM, each panel pixel 4x4, grey 17 x
 * level. Unpacked, it must equal the host render of the same scene through the same GRAY8 ->
 * Floyd-Steinberg -> GRAY4 path, bit for bit. */
static void test_lm3s_oled(void **state)
{
    (void)state;
    if (!have_qemu())
        fail_msg("qemu-system-arm is not installed (Debian: qemu-system-arm; make deps installs it)");
    char dir[] = "/tmp/scanshade-oled-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char uart[600], serial[700], mon[100], monarg[200], qlog[600], ppm[600];
    snprintf(uart, sizeof uart, "%s/uart", dir);
    snprintf(serial, sizeof serial, "file:%s", uart);
    snprintf(mon, sizeof mon, "%s/mon.sock", dir);
    snprintf(monarg, sizeof monarg, "unix:%s,server=on,wait=off", mon);
    snprintf(qlog, sizeof qlog, "%s/qemu.log", dir);
    snprintf(ppm, sizeof ppm, "%s/oled.ppm", dir);
    char *qargv[] = {"qemu-system-arm", "-M", "lm3s6965evb", "-display", "none", "-monitor", monarg, "-semihosting",
                     "-kernel", "firmware/build/lm3s6965evb/scanshade.elf", "-serial", serial, "-icount", "shift=0",
                     NULL};
    const pid_t qp = spawn(qargv, qlog);
    int i = 0;
    while (i++ < 1200 && !file_has(uart, " done"))
        usleep(50000);
    assert_true(file_has(uart, "lm3s6965evb oled phong: ticks "));
    assert_false(file_has(uart, "FAILED"));
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    snprintf(sa.sun_path, sizeof sa.sun_path, "%s", mon);
    assert_int_equal(connect(fd, (struct sockaddr *)&sa, sizeof sa), 0);
    char cmd[800];
    snprintf(cmd, sizeof cmd, "screendump %s\n", ppm);
    assert_true(write(fd, cmd, strlen(cmd)) == (ssize_t)strlen(cmd));
    const long want = 15 + 512L * 256 * 3; /* "P6\n512 256\n255\n" and the pixels */
    for (i = 0; i < 200 && file_size(ppm) < want; i++)
        usleep(50000);
    usleep(100000);
    assert_true(write(fd, "quit\n", 5) == 5);
    assert_int_equal(tu_wait_exit(qp, 30), 0);
    close(fd);

    FILE *f = fopen(ppm, "rb");
    assert_non_null(f);
    static uint8_t img[15 + 512 * 256 * 3];
    assert_int_equal(fread(img, 1, sizeof img, f), sizeof img);
    fclose(f);
    assert_memory_equal(img, "P6\n512 256\n255\n", 15);
    const uint8_t *px = img + 15;

    host_scene hs;
    assert_true(scene_demo(&hs, SHADE_PHONG, 128, 64));
    host_image g8 = {0};
    shade_stats st;
    assert_int_equal(fu_render(&hs.scene, 128, 64, SHADE_GRAY8, &g8, &st), SHADE_OK);
    int16_t err[128] = {0};
    uint8_t q[64];
    uint32_t wrong = 0, uneven = 0, lit = 0;
    for (uint16_t y = 0; y < 64; y++) {
        assert_int_equal(shade_dither_row(g8.pixels + (size_t)y * 128, SHADE_GRAY8, 128, y, SHADE_GRAY4,
                                          SHADE_DITHER_DIFFUSION, err, q), 0);
        for (uint32_t x = 0; x < 128; x++) {
            const unsigned want_level = ((unsigned)q[x / 2] >> (x % 2 ? 0 : 4)) & 15u;
            const uint8_t *p0 = px + ((size_t)(4 * y) * 512 + 4 * x) * 3;
            for (size_t dy = 0; dy < 4; dy++)
                for (size_t dx = 0; dx < 4; dx++)
                    for (size_t c = 0; c < 3; c++)
                        uneven += px[((4 * (size_t)y + dy) * 512 + 4 * x + dx) * 3 + c] != p0[0];
            wrong += p0[0] % 17 != 0 || p0[0] / 17 != want_level;
            lit += want_level > 1;
        }
    }
    /* SCANSHADE_OLED_PNG=docs/oled.png: the README's picture, the panel read back from QEMU
     * (left) beside the host render through the same path (right), both at the 4x4 scale */
    const char *pic = getenv("SCANSHADE_OLED_PNG");
    if (pic) {
        static uint8_t both[256][1024][3];
        memset(err, 0, sizeof err);
        for (uint16_t y = 0; y < 64; y++) {
            shade_dither_row(g8.pixels + (size_t)y * 128, SHADE_GRAY8, 128, y, SHADE_GRAY4, SHADE_DITHER_DIFFUSION, err, q);
            for (uint32_t x = 0; x < 512; x++)
                for (uint32_t dy = 0; dy < 4; dy++) {
                    const uint8_t *src = px + ((size_t)(4 * y + dy) * 512 + x) * 3;
                    const uint8_t v = (uint8_t)(17u * (((unsigned)q[x / 8] >> ((x / 4) % 2 ? 0 : 4)) & 15u));
                    memcpy(both[4 * y + dy][x], src, 3);
                    memset(both[4 * y + dy][512 + x], v, 3);
                }
        }
        assert_int_equal(image_write_rgb_png(pic, 1024, 256, &both[0][0][0]), 0);
    }
    print_message("lm3s6965evb OLED: %u of 8192 pixels differ from the host render, %u uneven 4x4 samples, %u pixels "
                  "above level 1 (host covers %u)\n", wrong, uneven, lit, st.pixels_covered);
    assert_int_equal(uneven, 0);
    assert_int_equal(wrong, 0);
    assert_true(lit > 1000);
    image_free(&g8);
    scene_free(&hs);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

int main(int argc, char **argv)
{
    (void)argc;
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", argv[0]);
    snprintf(bin_dir, sizeof bin_dir, "%s/..", dirname(tmp));
    signal(SIGPIPE, SIG_IGN);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_way),
        cmocka_unit_test(test_reliable_with_faults),
        cmocka_unit_test(test_reliable_gives_up),
        cmocka_unit_test(test_lm3s_oled),
    };
    return cmocka_run_group_tests_name("firmware", tests, NULL, NULL);
}
