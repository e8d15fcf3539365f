/* test_api.c - scanshade as a user meets it: every public header compiles alone as C11 and as
 * C++17 (-Wall -Wextra -Werror), the example at the top of scanshade.h compiles and renders a
 * mesh2c mesh, and `make install DESTDIR=...` gives headers, the library and scanshade.pc that
 * a consumer program builds against with `pkg-config --cflags --libs scanshade`; a CMake project
 * takes it with add_subdirectory and the target's own option. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <sys/wait.h>
#include <unistd.h>

#include "scanshade.h"

static char dir[64];

static int sh(const char *cmd)
{
    char full[8000];
    snprintf(full, sizeof full, "(%s) > %s/out.txt 2>&1", cmd, dir);
    const int st = system(full);
    if (st != 0) {
        char show[8200];
        snprintf(show, sizeof show, "cat %s/out.txt >&2", dir);
        if (system(show) != 0)
            print_message("(no output)\n");
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static void test_headers_alone(void **state)
{
    (void)state;
    static const char *const headers[] = {"scanshade.h", "scanshade/dither.h", "scanshade/fixed.h", "scanshade/geom.h", "scanshade/light.h",
                                          "scanshade/mesh.h", "scanshade/panel.h", "scanshade/render.h", "scanshade/sink.h",
                                          "scanshade/wire.h"};
    char count[100]; /* every public header is in the list */
    snprintf(count, sizeof count, "test $(ls include/scanshade/*.h | wc -l) -eq %zu", sizeof headers / sizeof headers[0] - 1);
    assert_int_equal(sh(count), 0);
    for (size_t i = 0; i < sizeof headers / sizeof headers[0]; i++) {
        char cmd[1200];
        snprintf(cmd, sizeof cmd,
                 "printf '#include \"%s\"\\nint main(void) { return 0; }\\n' > %s/h.c && cp %s/h.c %s/h.cpp && "
                 "cc -std=c11 -Wall -Wextra -Werror -Iinclude -c %s/h.c -o %s/h.o && "
                 "c++ -std=c++17 -Wall -Wextra -Werror -Iinclude -c %s/h.cpp -o %s/hpp.o",
                 headers[i], dir, dir, dir, dir, dir, dir, dir);
        print_message("%s as C11 and C++17\n", headers[i]);
        assert_int_equal(sh(cmd), 0);
    }
}

static void test_example_in_the_header(void **state)
{
    (void)state;
    char cmd[2000];
    /* the lines between EXAMPLE BEGIN and END, less the comment's " *   " */
    snprintf(cmd, sizeof cmd,
             "sed -n '/EXAMPLE BEGIN/,/EXAMPLE END/p' include/scanshade.h | sed '1d;$d' | sed -e 's/^ \\*   //' -e 's/^ \\*$//' > %s/ex.c && "
             "build/scanshade mesh2c tests/data/cube.obj --name model -o %s/model.c && "
             "cc -std=c11 -Wall -Wextra -Werror -Iinclude %s/ex.c %s/model.c build/libscanshade.a -o %s/ex && "
             "%s/ex > %s/ex.txt && grep -q '^ok: [1-9][0-9]* pixels covered' %s/ex.txt",
             dir, dir, dir, dir, dir, dir, dir, dir);
    assert_int_equal(sh(cmd), 0);
}

static void test_install_and_pkg_config(void **state)
{
    (void)state;
    char path[200], cmd[3000], want[32];
    snprintf(want, sizeof want, "^%d.%d ok$", SHADE_VERSION_MAJOR, SHADE_VERSION_MINOR);
    snprintf(path, sizeof path, "%s/consumer.c", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("#include <scanshade.h>\n#include <stdio.h>\n"
          "int main(void)\n{\n    printf(\"%d.%d %s\\n\", SHADE_VERSION_MAJOR, SHADE_VERSION_MINOR,\n"
          "           shade_status_text(SHADE_OK));\n    return 0;\n}\n", f);
    fclose(f);
    /* shared by default (pkg-config's -lscanshade finds the .so first), then the archive;
     * the shared one exports shade_* and none of the shade__* internals */
    snprintf(cmd, sizeof cmd,
             "make -s install OUT=build DESTDIR=%s/root PREFIX=/usr/local && "
             "test -f %s/root/usr/local/include/scanshade.h && test -f %s/root/usr/local/lib/libscanshade.a && "
             "test -x %s/root/usr/local/bin/scanshade && test -L %s/root/usr/local/lib/libscanshade.so && "
             "export PKG_CONFIG_PATH=%s/root/usr/local/lib/pkgconfig PKG_CONFIG_SYSROOT_DIR=%s/root && "
             "cc %s/consumer.c $(pkg-config --cflags --libs scanshade) -o %s/consumer && "
             "readelf -d %s/consumer | grep -q 'NEEDED.*libscanshade.so.0' && "
             "LD_LIBRARY_PATH=%s/root/usr/local/lib %s/consumer | grep -q '%s' && "
             "nm -D --defined-only %s/root/usr/local/lib/libscanshade.so.0 | grep -q ' shade_render$' && "
             "! nm -D --defined-only %s/root/usr/local/lib/libscanshade.so.0 | grep -q -v ' shade_[a-z]' && "
             "cc %s/consumer.c $(pkg-config --cflags scanshade) %s/root/usr/local/lib/libscanshade.a -o %s/consumer-static && "
             "! readelf -d %s/consumer-static | grep -q libscanshade && %s/consumer-static | grep -q '%s'",
             dir, dir, dir, dir, dir, dir, dir, dir, dir, dir, dir, dir, want, dir, dir, dir, dir, dir, dir, dir, want);
    assert_int_equal(sh(cmd), 0);
}

/* One version everywhere a consumer's tools read it: the header's macros, CMake's project(),
 * PlatformIO's library.json and the Makefile's shared-library name. */
static void test_versions_agree(void **state)
{
    (void)state;
    char want[32];
    snprintf(want, sizeof want, "%d.%d.%d", SHADE_VERSION_MAJOR, SHADE_VERSION_MINOR, SHADE_VERSION_PATCH);
    char cmd[600];
    snprintf(cmd, sizeof cmd,
             "grep -q 'project(scanshade VERSION %s ' CMakeLists.txt && grep -q '\"version\": \"%s\"' library.json && "
             "make -s -p -n 2>/dev/null | grep -q '^SO_NAME := libscanshade.so.%s$'",
             want, want, want);
    assert_int_equal(sh(cmd), 0);
}

/* CMake: a consumer project that takes scanshade with add_subdirectory, with the polygon limit
 * set as the target's option, builds and renders. */
static void test_cmake_consumer(void **state)
{
    (void)state;
    char path[200], cmd[3000], cwd[1024];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(path, sizeof path, "%s/cm", dir);
    snprintf(cmd, sizeof cmd, "mkdir -p %s && build/scanshade mesh2c tests/data/cube.obj --name model -o %s/model.c", path, path);
    assert_int_equal(sh(cmd), 0);
    snprintf(cmd, sizeof cmd,
             "sed -n '/EXAMPLE BEGIN/,/EXAMPLE END/p' include/scanshade.h | sed '1d;$d' | "
             "sed -e 's/^ \\*   //' -e 's/^ \\*$//' > %s/main.c", path);
    assert_int_equal(sh(cmd), 0);
    char lists[300];
    snprintf(lists, sizeof lists, "%s/CMakeLists.txt", path);
    FILE *f = fopen(lists, "w");
    assert_non_null(f);
    fprintf(f, "cmake_minimum_required(VERSION 3.13)\nproject(consumer C)\n"
               "set(SCANSHADE_MAX_POLY_VERTS 8 CACHE STRING \"\" FORCE)\n"
               "add_subdirectory(%s scanshade)\nadd_executable(app main.c model.c)\n"
               "target_link_libraries(app PRIVATE scanshade)\n", cwd);
    fclose(f);
    snprintf(cmd, sizeof cmd,
             "cmake -S %s -B %s/b > /dev/null && cmake --build %s/b > /dev/null && %s/b/app | grep -q '^ok:' && "
             "grep -q 'SHADE_MAX_POLY_VERTS=8' %s/b/CMakeFiles/app.dir/flags.make",
             path, path, path, path, path);
    assert_int_equal(sh(cmd), 0);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/scanshade-api-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_headers_alone),
        cmocka_unit_test(test_example_in_the_header),
        cmocka_unit_test(test_install_and_pkg_config),
        cmocka_unit_test(test_cmake_consumer), cmocka_unit_test(test_versions_agree),
    };
    return cmocka_run_group_tests_name("api", tests, setup, teardown);
}
