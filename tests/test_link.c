/* test_link.c - the host transports and programs: libserialport's real open, configure, write,
 * drain, read and timeout paths over a pty (through the test-only LD_PRELOAD shim; without it the
 * link opens the pty with termios, as stock libserialport cannot), its errors
 * for a missing port and a bad baud rate, and the sender and the display simulator as separate
 * processes over a pty and a Unix socket, one-way and reliable: frames arrive bit-exact and
 * equal the in-process render. A silent peer ends in a timeout, not a hang. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <poll.h>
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
#include <termios.h>
#include <unistd.h>
#include <cmocka.h>
#include <time.h>

#include "test_util.h"

#include "frame_util.h"
#include "link.h"
#include "scene.h"

static char bin_dir[4096];  /* where scanshade, scanshade-display and libspshim.so are */
static char self_path[4096];

static void path_of(char *out, size_t n, const char *name) { snprintf(out, n, "%s/%s", bin_dir, name); }

/* A pty master in raw mode; *slave gets the slave's path. */
static int make_pty(char *slave, size_t n)
{
    const int m = posix_openpt(O_RDWR | O_NOCTTY);
    assert_true(m >= 0);
    assert_int_equal(grantpt(m), 0);
    assert_int_equal(unlockpt(m), 0);
    struct termios t;
    tcgetattr(m, &t);
    cfmakeraw(&t);
    tcsetattr(m, TCSANOW, &t);
    snprintf(slave, n, "%s", ptsname(m));
    return m;
}

/* Child side of the libserialport test: open the pty slave through libserialport, write, drain,
 * read the answer, then time out. Exit status says which step failed. */
static int sp_child(const char *pts)
{
    char err[512];
    host_link *l = link_open(pts, 115200, 1000, err, sizeof err);
    if (!l) {
        fprintf(stderr, "sp child: %s\n", err);
        return 10;
    }
    if (link_write(l, (const uint8_t *)"ping", 4) != 0 || link_drain(l) != 0)
        return 11;
    uint8_t buf[16];
    size_t got = 0;
    for (int tries = 0; tries < 20 && got < 4; tries++) {
        const long r = link_read(l, buf + got, sizeof buf - got, 100);
        if (r < 0)
            return 12;
        got += (size_t)r;
    }
    if (got != 4 || memcmp(buf, "pong", 4) != 0)
        return 13;
    if (link_read(l, buf, sizeof buf, 300) != 0) /* nothing more comes: the timeout path */
        return 14;
    link_close(l);
    return 0;
}

static pid_t spawn(char *const argv[], int preload, int *out_fd)
{
    int p[2];
    if (out_fd)
        assert_int_equal(pipe(p), 0);
    const pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (preload) {
            char shim[4200];
            path_of(shim, sizeof shim, "tests/libspshim.so");
            const char *old = getenv("LD_PRELOAD");
            char both[8500];
            snprintf(both, sizeof both, "%s%s%s", old ? old : "", old ? ":" : "", shim);
            setenv("LD_PRELOAD", both, 1);
            /* under ASan the runtime wants to be first; the shim only wraps three libc calls */
            setenv("ASAN_OPTIONS", "verify_asan_link_order=0", 1);
        }
        signal(SIGPIPE, SIG_DFL); /* the programs must cope with SIGPIPE themselves */
        if (out_fd) {
            dup2(p[1], STDOUT_FILENO);
            close(p[0]);
            close(p[1]);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    if (out_fd) {
        close(p[1]);
        *out_fd = p[0];
    }
    return pid;
}


static void test_missing_port_and_bad_baud(void **state)
{
    (void)state;
    char err[512];
    assert_null(link_open("/dev/scanshade-no-such-port", 115200, 100, err, sizeof err));
    print_message("missing port: %s\n", err);
    assert_non_null(strstr(err, "no such port"));
    assert_null(link_open("/dev/null", 123457, 100, err, sizeof err));
    print_message("bad baud: %s\n", err);
    assert_non_null(strstr(err, "baud"));
    assert_null(link_open("unix:/tmp/scanshade-no-such-socket", 0, 100, err, sizeof err));
    assert_non_null(strstr(err, "cannot connect"));
    assert_null(link_open("bogus", 0, 100, err, sizeof err));
    assert_non_null(strstr(err, "not a port"));
    /* libserialport's own error for a device that is not a serial port */
    assert_null(link_open("/dev/null", 115200, 100, err, sizeof err));
    print_message("not a serial port: %s\n", err);
}

static void run_sp_child(int preload, int want_status)
{
    char pts[256];
    const int m = make_pty(pts, sizeof pts);
    char *argv[] = {self_path, "--sp-child", pts, NULL};
    const pid_t pid = spawn(argv, preload, NULL);
    if (want_status == 0) {
        uint8_t buf[8];
        size_t got = 0;
        for (int i = 0; i < 200 && got < 4; i++) {
            struct pollfd p = {m, POLLIN, 0};
            if (poll(&p, 1, 20) > 0) {
                const ssize_t r = read(m, buf + got, sizeof buf - got);
                if (r > 0)
                    got += (size_t)r;
            }
        }
        assert_int_equal(got, 4);
        assert_memory_equal(buf, "ping", 4);
        assert_int_equal(write(m, "pong", 4), 4);
    }
    const int st = tu_wait_exit(pid, 10);
    print_message("libserialport over a pty %s the shim: child exit %d\n", preload ? "with" : "without", st);
    assert_int_equal(st, want_status);
    close(m);
}

static void test_libserialport_over_pty(void **state)
{
    (void)state;
    run_sp_child(1, 0);  /* open, configure, write, drain, read, timeout: all real sp_* calls */
    /* without the shim libserialport 0.1.1 refuses a pty (DESIGN.md): link_open then opens it
     * with termios, and the same exchange works */
    run_sp_child(0, 0);
}

static uint8_t expected[3][320 * 240 * 2];

static void render_expected(void)
{
    for (int m = 0; m < 3; m++) {
        host_scene hs;
        assert_true(scene_demo(&hs, (shade_shading)m, 320, 240));
        host_image img = {0};
        assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_RGB565, &img, NULL), SHADE_OK);
        memcpy(expected[m], img.pixels, sizeof expected[m]);
        image_free(&img);
        scene_free(&hs);
    }
}

static void check_frames(const char *dir)
{
    for (int m = 0; m < 3; m++) {
        char path[4300];
        snprintf(path, sizeof path, "%s/frame-%04d.raw", dir, m + 1);
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        static uint8_t got[320 * 240 * 2];
        assert_int_equal(fread(got, 1, sizeof got, f), sizeof got);
        fclose(f);
        assert_memory_equal(got, expected[m], sizeof got);
        snprintf(path, sizeof path, "%s/frame-%04d.png", dir, m + 1);
        struct stat st;
        assert_int_equal(stat(path, &st), 0);
    }
}

/* display --pty in one process, send --port SLAVE in another: through libserialport with the
 * test shim, or without it, as a user runs it, where the sender opens the pty with termios;
 * `delay_ms` holds the sender back, longer than the display's --timeout */
static void pty_pair(int reliable, int preload, int delay_ms)
{
    char dir[] = "/tmp/scanshade-link-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char disp[4200], send[4200];
    path_of(disp, sizeof disp, "scanshade-display");
    path_of(send, sizeof send, "scanshade");
    char *dargv[] = {disp, "--pty", "--frames", "3", "--raw", "--quiet", "--timeout", delay_ms ? "0.5" : "20", "--out", dir,
                     reliable ? "--reliable" : "--quiet", NULL};
    int out;
    const pid_t dp = spawn(dargv, 0, &out);
    char line[512] = {0};
    size_t n = 0;
    while (n + 1 < sizeof line) {
        struct pollfd p = {out, POLLIN, 0};
        assert_true(poll(&p, 1, 5000) > 0);
        if (read(out, line + n, 1) != 1 || line[n] == '\n')
            break;
        n++;
    }
    line[n] = 0;
    char pts[256];
    assert_int_equal(sscanf(line, "display: listening on %255s", pts), 1);
    char *sargv[] = {send, "send", "--port", pts, "--baud", "921600", "--encoding", "delta",
                     reliable ? "--reliable" : NULL, NULL};
    if (delay_ms)
        usleep((useconds_t)delay_ms * 1000);
    const pid_t sp = spawn(sargv, preload, NULL);
    const int ss = tu_wait_exit(sp, 30), ds = tu_wait_exit(dp, 30);
    print_message("pty %s%s%s: sender exit %d, display exit %d\n", reliable ? "reliable" : "one-way",
                  preload ? ", libserialport through the shim" : ", no shim", delay_ms ? ", late sender" : "", ss, ds);
    assert_int_equal(ss, 0);
    assert_int_equal(ds, 0);
    check_frames(dir);
    close(out);
}

static void test_pty_processes_one_way(void **state)
{
    (void)state;
    pty_pair(0, 1, 0);
}

static void test_pty_processes_reliable(void **state)
{
    (void)state;
    pty_pair(1, 1, 0);
}

/* The README's workflow as it stands: stock libserialport cannot open a pty, so the sender
 * opens it with termios. Once failed with "cannot find serial port /dev/pts/N". */
static void test_pty_without_shim(void **state)
{
    (void)state;
    pty_pair(0, 0, 0);
    pty_pair(1, 0, 0);
}

/* A --pty display waits for its first sender past --timeout (once it gave up after it). */
static void test_pty_waits_for_a_sender(void **state)
{
    (void)state;
    pty_pair(0, 0, 1500);
}

/* Runs `sh -c script` with $B the programs' directory; returns its exit status, stderr in err. */
static int sh_status(const char *script, char *err, size_t errlen)
{
    char cmd[9000];
    snprintf(cmd, sizeof cmd, "B='%s'; export B; sh -c '%s' 2>/tmp/scanshade-link.err", bin_dir, script);
    const int st = system(cmd);
    FILE *f = fopen("/tmp/scanshade-link.err", "r");
    size_t n = f ? fread(err, 1, errlen - 1, f) : 0;
    err[n] = 0;
    if (f)
        fclose(f);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* A one-way sender whose reader never reads gives up after the write timeout (it hung on a
 * FIFO, a pty or a socket), and one whose reader has gone is told so (SIGPIPE killed it with
 * 141 and no word). */
static void test_writes_time_out_and_survive_sigpipe(void **state)
{
    (void)state;
    char err[2000];
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    int st = sh_status("d=$(mktemp -d); mkfifo $d/f; (sleep 30 < $d/f) & r=$!; "
                       "$B/scanshade send --size 1024x768 --encoding raw --repeat 20 > $d/f; s=$?; kill $r; rm -rf $d; exit $s",
                       err, sizeof err);
    clock_gettime(CLOCK_MONOTONIC, &b);
    const double secs = (double)(b.tv_sec - a.tv_sec) + (double)(b.tv_nsec - a.tv_nsec) / 1e9;
    print_message("sender, FIFO nobody reads: exit %d after %.1f s: %s", st, secs, err);
    assert_int_equal(st, 1);
    assert_true(secs < 20);
    assert_non_null(strstr(err, "nothing has read"));
    st = sh_status("($B/scanshade send --size 320x240 --repeat 50; echo $? > /tmp/scanshade-sp.st) "
                   "| head -c 1000 > /dev/null; exit $(cat /tmp/scanshade-sp.st)", err, sizeof err);
    print_message("sender, reader gone: exit %d: %s", st, err);
    assert_int_equal(st, 1);
    assert_non_null(strstr(err, "closed the link"));
    assert_non_null(strstr(err, " frame(s) of 320x240 to stdio")); /* and the summary still comes */
    /* a reliable display whose sender dies mid-frame: a summary and exit 1, not SIGPIPE's 141 */
    st = sh_status("d=$(mktemp -d); $B/scanshade-display --listen $d/s --reliable --quiet --out $d & p=$!; "
                   "for i in 1 2 3 4 5 6 7 8 9 10; do [ -S $d/s ] && break; sleep 0.1; done; "
                   "$B/scanshade send --connect $d/s --reliable --size 1024x768 --repeat 20 2>/dev/null & q=$!; "
                   "sleep 0.7; kill -9 $q; wait $p; s=$?; rm -rf $d; exit $s",
                   err, sizeof err);
    print_message("reliable display, sender killed: exit %d: %s", st, err);
    /* killed inside a frame: that frame is reported, exit 1; killed between two (a slow,
     * sanitized build can be): nothing was lost, exit 0. Never SIGPIPE's silent 141. */
    assert_true(st == 0 || st == 1);
    assert_non_null(strstr(err, "summary:"));
    if (st == 1)
        assert_non_null(strstr(err, "ended inside frame"));
}

/* A stream that ends inside a frame, or that held no frame at all, is reported and fails;
 * both once ended "N complete, 0 incomplete", exit 0. */
static void test_partial_and_empty_streams(void **state)
{
    (void)state;
    char err[4000];
    int st = sh_status("d=$(mktemp -d); $B/scanshade send --size 64x48 --repeat 2 --encoding raw > $d/s 2>/dev/null; "
                       "n=$(wc -c < $d/s); head -c $((n * 3 / 4)) $d/s | $B/scanshade-display --out $d --quiet; s=$?; rm -rf $d; exit $s",
                       err, sizeof err);
    print_message("display, stream cut inside a frame: exit %d: %s", st, err);
    assert_int_equal(st, 1);
    assert_non_null(strstr(err, "ended inside frame"));
    assert_non_null(strstr(err, "1 incomplete"));
    st = sh_status("d=$(mktemp -d); head -c 5000 /dev/urandom | tr -d \"\\000\" | $B/scanshade-display --out $d --quiet; s=$?; rm -rf $d; exit $s",
                   err, sizeof err);
    print_message("display, nothing decodable: exit %d: %s", st, err);
    assert_int_equal(st, 1);
    assert_non_null(strstr(err, "no frame was decoded"));
}

/* GRAY4 and MONO1 over the wire (packed rows, x and count in bytes): what scanshade-display
 * writes is, byte for byte, the PNG render -o writes for the same frame; an odd width leaves
 * a row's last byte part-used. */
static void test_packed_formats_end_to_end(void **state)
{
    (void)state;
    char err[4000];
    const char *const fmts[2] = {"gray4", "mono1"};
    for (int k = 0; k < 2; k++) {
        char script[2000];
        snprintf(script, sizeof script,
                 "d=$(mktemp -d); r=\"$B/scanshade render tests/data/cube.obj --shading gouraud --size 97x61 "
                 "--format %s --dither diffusion\"; $r --to - 2>/dev/null | "
                 "$B/scanshade-display --stdin --out $d --quiet && $r -o $d/file.png 2>/dev/null && "
                 "cmp $d/frame-0001.png $d/file.png >&2; s=$?; rm -rf $d; exit $s",
                 fmts[k]);
        const int st = sh_status(script, err, sizeof err);
        print_message("%s over the wire: exit %d: %s", fmts[k], st, err);
        assert_int_equal(st, 0);
        assert_non_null(strstr(err, "1 frame(s) complete"));
    }
}

/* send --spin N: N frames a turn. With --repeat 2 the fifth frame is the first again (a full
 * turn later, byte for byte), the second differs from the first, and the first is the frame
 * send makes without --spin (a turn of 0 changes nothing). */
static void test_send_spin(void **state)
{
    (void)state;
    char err[4000];
    const int st = sh_status("d=$(mktemp -d); mkdir $d/a $d/b; "
                             "$B/scanshade send --spin 4 --repeat 2 --shading gouraud --size 64x48 2>/dev/null | "
                             "$B/scanshade-display --stdin --out $d/a --quiet && "
                             "$B/scanshade send --shading gouraud --size 64x48 2>/dev/null | "
                             "$B/scanshade-display --stdin --out $d/b --quiet 2>/dev/null && "
                             "cmp $d/a/frame-0001.png $d/a/frame-0005.png >&2 && "
                             "cmp $d/a/frame-0001.png $d/b/frame-0001.png >&2 && "
                             "! cmp -s $d/a/frame-0001.png $d/a/frame-0002.png && "
                             "! cmp -s $d/a/frame-0002.png $d/a/frame-0003.png; s=$?; rm -rf $d; exit $s",
                             err, sizeof err);
    print_message("send --spin 4 --repeat 2: exit %d: %s", st, err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(err, "8 frame(s) complete"));
}

static void test_unix_socket_reliable(void **state)
{
    (void)state;
    char dir[] = "/tmp/scanshade-sock-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char sock[4300], disp[4200], send[4200];
    snprintf(sock, sizeof sock, "%s/link.sock", dir);
    path_of(disp, sizeof disp, "scanshade-display");
    path_of(send, sizeof send, "scanshade");
    char *dargv[] = {disp, "--listen", sock, "--frames", "3", "--raw", "--quiet", "--reliable", "--out", dir, NULL};
    const pid_t dp = spawn(dargv, 0, NULL);
    for (int i = 0; i < 200 && access(sock, F_OK) != 0; i++)
        usleep(10000);
    char *sargv[] = {send, "send", "--connect", sock, "--reliable", "--encoding", "raw", NULL};
    const pid_t sp = spawn(sargv, 0, NULL);
    assert_int_equal(tu_wait_exit(sp, 30), 0);
    assert_int_equal(tu_wait_exit(dp, 30), 0);
    check_frames(dir);
}

static void test_silent_peers_time_out(void **state)
{
    (void)state;
    char send[4200], disp[4200], fds[64];
    path_of(send, sizeof send, "scanshade");
    path_of(disp, sizeof disp, "scanshade-display");
    /* a reliable sender whose display never answers */
    int down[2], up[2];
    assert_int_equal(pipe(down), 0);
    assert_int_equal(pipe(up), 0);
    snprintf(fds, sizeof fds, "fd:%d,%d", up[0], down[1]);
    char *sargv[] = {send, "send", "--to", fds, "--reliable", "--timeout-ms", "10", NULL};
    const pid_t sp = spawn(sargv, 0, NULL);
    const int ss = tu_wait_exit(sp, 20);
    print_message("reliable sender, silent display: exit %d\n", ss);
    assert_int_equal(ss, 1);
    /* a display whose sender never sends */
    int idle[2];
    assert_int_equal(pipe(idle), 0);
    snprintf(fds, sizeof fds, "fd:%d,%d", idle[0], idle[1]);
    char *dargv[] = {disp, "--port", fds, "--wait", "0.5", "--quiet", "--out", "/tmp", NULL};
    const pid_t dp = spawn(dargv, 0, NULL);
    const int ds = tu_wait_exit(dp, 20);
    print_message("display, silent sender: exit %d\n", ds);
    assert_int_equal(ds, 3);
    close(down[0]), close(down[1]), close(up[0]), close(up[1]), close(idle[0]), close(idle[1]);
}

static int setup(void **state)
{
    (void)state;
    render_expected();
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--sp-child") == 0)
        return sp_child(argv[2]);
    snprintf(self_path, sizeof self_path, "%s", argv[0]);
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", argv[0]);
    snprintf(bin_dir, sizeof bin_dir, "%s/..", dirname(tmp));
    signal(SIGPIPE, SIG_IGN);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_missing_port_and_bad_baud),
        cmocka_unit_test(test_libserialport_over_pty),
        cmocka_unit_test(test_pty_processes_one_way),
        cmocka_unit_test(test_pty_processes_reliable),
        cmocka_unit_test(test_unix_socket_reliable),
        cmocka_unit_test(test_packed_formats_end_to_end),
        cmocka_unit_test(test_send_spin),
        cmocka_unit_test(test_silent_peers_time_out),
        cmocka_unit_test(test_pty_without_shim),
        cmocka_unit_test(test_pty_waits_for_a_sender),
        cmocka_unit_test(test_writes_time_out_and_survive_sigpipe),
        cmocka_unit_test(test_partial_and_empty_streams),
    };
    return cmocka_run_group_tests_name("link", tests, setup, NULL);
}
