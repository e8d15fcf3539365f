/* test_measure.c - shade_measure against the renderer itself: for scenes seen from many
 * places (inside the objects too, where the near plane and the guard band clip), at several
 * sizes, in every mode, with and without culling, the size it gives is the size a dry run in
 * a worst-case work area reports through edges_needed and polygons_drawn, a render fits in exactly that size,
 * and one byte less is refused. Its argument errors are the renderer's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "scene.h"
#include "test_util.h"

static int null_row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    (void)y, (void)px, (void)w;
    ++*(uint32_t *)u;
    return 0;
}

/* The work area size from a dry run in the worst case, as the host did before shade_measure. */
static size_t dry_run_size(const shade_scene *s, const shade_target *t)
{
    shade_work_dims d;
    shade_scene_dims(s, t->width, t->height, t->format, &d);
    const size_t worst = shade_work_size(&d);
    void *work = aligned_alloc(8, (worst + 7) & ~(size_t)7);
    assert_non_null(work);
    const shade_target dry = {t->width, t->height, t->format, NULL};
    shade_stats st;
    assert_int_equal(shade_render(s, &dry, work, worst, &st), SHADE_OK);
    free(work);
    d.edges = st.edges_needed;
    d.drawn = st.polygons_drawn;
    return shade_work_size(&d);
}

static unsigned clipped_cases; /* scenes in which some polygon was clipped */

/* shade_measure equals the dry run, the frame renders in that many bytes and not in one less. */
static void check(const shade_scene *s, uint16_t w, uint16_t h, shade_format f)
{
    uint32_t rows = 0;
    const shade_sink sink = {&rows, NULL, null_row, NULL};
    const shade_target t = {w, h, f, &sink};
    size_t bytes = 0;
    const shade_status r = shade_measure(s, &t, &bytes);
    if (r != SHADE_OK)
        print_message("%ux%u format %d shading %d: %s\n", w, h, (int)f, (int)s->shading, shade_status_text(r));
    assert_int_equal(r, SHADE_OK);
    assert_int_equal(bytes, dry_run_size(s, &t));
    void *work = aligned_alloc(8, (bytes + 7) & ~(size_t)7);
    assert_non_null(work);
    shade_stats st;
    assert_int_equal(shade_render(s, &t, work, bytes, &st), SHADE_OK);
    assert_int_equal(rows, h);
    clipped_cases += st.polygons_clipped > 0;
    assert_int_not_equal(shade_render(s, &t, work, bytes - 1, &st), SHADE_OK);
    free(work);
}

static void test_measure_is_the_render(void **state)
{
    (void)state;
    static const uint16_t sizes[][2] = {{320, 240}, {160, 128}, {1024, 768}, {7, 3}, {40, 200}};
    uint64_t rng = 0x5eed5eedu;
    unsigned cases = 0;
    for (int mode = 0; mode < 3; mode++)
        for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++)
            for (int which = 0; which < 3; which++) {
                host_scene hs;
                const uint16_t w = sizes[z][0], h = sizes[z][1];
                const int ok = which == 0   ? scene_demo(&hs, (shade_shading)mode, w, h)
                               : which == 1 ? scene_small(&hs, (shade_shading)mode, w, h)
                                            : scene_reference(&hs, (shade_shading)mode);
                assert_true(ok);
                check(&hs.scene, w, h, SHADE_RGB565);
                cases++;
                /* eyes all around, from far away to inside the objects */
                for (int k = 0; k < 6; k++) {
                    const double r = 0.3 + (double)(tu_rand64(&rng) % 1000) / 120.0;
                    const double a = (double)(tu_rand64(&rng) % 6283) / 1000.0;
                    const double b = (double)(tu_rand64(&rng) % 3000) / 1000.0 - 1.5;
                    const shade_vec3 eye = {shapes_q16(r * cos(b) * sin(a)), shapes_q16(r * sin(b)),
                                            shapes_q16(r * cos(b) * cos(a) - 3.0 * (which == 2))};
                    const shade_vec3 at = {0, 0, which == 2 ? -3 * SHADE_ONE_Q16 : 0}, up = {0, SHADE_ONE_Q16, 0};
                    if (shade_look_at(&hs.scene.camera.view, eye, at, up) != 0)
                        continue;
                    hs.scene.flags ^= k & 1 ? SHADE_NO_CULL : 0;
                    check(&hs.scene, w, h, k == 3 ? SHADE_GRAY8 : k == 5 ? SHADE_RGB888 : SHADE_RGB565);
                    cases++;
                }
                scene_free(&hs);
            }
    print_message("%u scenes (%u with clipped polygons): shade_measure equals the dry run's size, and renders "
                  "fit it exactly\n", cases, clipped_cases);
    assert_true(clipped_cases > cases / 10);
}

static void test_measure_errors(void **state)
{
    (void)state;
    host_scene hs;
    assert_true(scene_demo(&hs, SHADE_GOURAUD, 320, 240));
    const shade_target t = {320, 240, SHADE_RGB565, NULL};
    size_t bytes = 1;
    assert_int_equal(shade_measure(&hs.scene, &t, NULL), SHADE_ERR_ARGS);
    assert_int_equal(shade_measure(NULL, &t, &bytes), SHADE_ERR_ARGS);
    assert_int_equal(bytes, 0);
    const shade_target empty = {0, 240, SHADE_RGB565, NULL};
    assert_int_equal(shade_measure(&hs.scene, &empty, &bytes), SHADE_ERR_ARGS);
    /* a mesh with an index past its vertices */
    shade_mesh bad = *hs.objects[0].mesh;
    const uint32_t total = shade_mesh_poly_first(&bad, bad.polygon_count);
    uint16_t *idx = malloc(sizeof(uint16_t) * total);
    assert_non_null(idx);
    memcpy(idx, bad.indices, sizeof(uint16_t) * total);
    idx[4] = (uint16_t)bad.vertex_count;
    bad.indices = idx;
    const shade_mesh *keep = hs.objects[0].mesh;
    hs.objects[0].mesh = &bad;
    assert_int_equal(shade_measure(&hs.scene, &t, &bytes), SHADE_ERR_MESH);
    hs.objects[0].mesh = keep;
    free(idx);
    scene_free(&hs);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_measure_is_the_render),
        cmocka_unit_test(test_measure_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
