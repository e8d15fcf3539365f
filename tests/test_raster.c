/* test_raster.c - the fill convention: pixel centres, the top-left rule, no cracks and no
 * double hits where polygons share edges, even-odd fill of concave polygons. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "test_util.h"

#include "frame_util.h"
#include "scene.h"

static uint64_t rng_state = 0x13198A2E03707344u;
static double urand(void) { return (double)(tu_rand64(&rng_state) >> 11) / 9007199254740992.0; }

#define SIZE 256 /* 256 x 256 with tan 0.5 at z = -1: screen = 128 + 256 x, exact in q28_4 */

/* A grid of nx x ny cells over eye-space [x0, x1] x [y0, y1] at z = -1, interior vertices
 * jittered by up to `jitter` of a cell, each cell one quad or two triangles at random. */
static void grid_mesh(host_mesh *hm, unsigned nx, unsigned ny, double x0, double x1, double y0,
                      double y1, double jitter)
{
    const uint32_t nv = (nx + 1) * (ny + 1), maxp = 2 * nx * ny;
    memset(hm, 0, sizeof *hm);
    hm->positions = calloc(nv, sizeof *hm->positions);
    hm->normals = calloc(nv, sizeof *hm->normals);
    hm->indices = calloc(4 * maxp, sizeof *hm->indices);
    hm->poly_start = calloc(maxp + 1, sizeof *hm->poly_start);
    for (unsigned j = 0; j <= ny; j++)
        for (unsigned i = 0; i <= nx; i++) {
            double x = x0 + (x1 - x0) * i / nx, y = y0 + (y1 - y0) * j / ny;
            if (i > 0 && i < nx)
                x += (urand() - 0.5) * 2 * jitter * (x1 - x0) / nx;
            if (j > 0 && j < ny)
                y += (urand() - 0.5) * 2 * jitter * (y1 - y0) / ny;
            shade_vec3 *p = &hm->positions[j * (nx + 1) + i];
            p->x = shapes_q16(x);
            p->y = shapes_q16(y);
            p->z = -SHADE_ONE_Q16;
            hm->normals[j * (nx + 1) + i] = (shade_vec3_q14){0, 0, SHADE_ONE_Q14};
        }
    uint32_t np = 0, k = 0;
    for (unsigned j = 0; j < ny; j++)
        for (unsigned i = 0; i < nx; i++) {
            const uint16_t a = (uint16_t)(j * (nx + 1) + i), b = (uint16_t)(a + 1),
                           c = (uint16_t)(a + nx + 2), d = (uint16_t)(a + nx + 1);
            const double r = urand();
            /* counter-clockwise in eye space (y up): a b c d */
            if (r < 0.3) {
                hm->poly_start[np++] = k;
                hm->indices[k++] = a, hm->indices[k++] = b, hm->indices[k++] = c, hm->indices[k++] = d;
            } else if (r < 0.65) {
                hm->poly_start[np++] = k;
                hm->indices[k++] = a, hm->indices[k++] = b, hm->indices[k++] = c;
                hm->poly_start[np++] = k;
                hm->indices[k++] = a, hm->indices[k++] = c, hm->indices[k++] = d;
            } else {
                hm->poly_start[np++] = k;
                hm->indices[k++] = a, hm->indices[k++] = b, hm->indices[k++] = d;
                hm->poly_start[np++] = k;
                hm->indices[k++] = b, hm->indices[k++] = c, hm->indices[k++] = d;
            }
        }
    hm->poly_start[np] = k;
    hm->mesh = (shade_mesh){.positions = hm->positions, .normals = hm->normals, .indices = hm->indices,
                            .poly_start = hm->poly_start, .vertex_count = nv, .polygon_count = np};
    assert_int_equal(shade_mesh_check(&hm->mesh), 0);
}

static void flat_scene(shade_scene *s, shade_object *o, const shade_mesh *m, shade_shading mode)
{
    memset(s, 0, sizeof *s);
    memset(o, 0, sizeof *o);
    o->mesh = m;
    o->model = shade_transform_identity();
    o->material = scene_material(0.5, 0.6, 0.7, 1.0, 0.0, 0.0, 1);
    s->objects = o;
    s->object_count = 1;
    s->ambient = (shade_rgb){SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16};
    s->camera.view = shade_transform_identity();
    s->camera.tan_half_x = s->camera.tan_half_y = SHADE_ONE_Q16 / 2;
    s->camera.near = SHADE_ONE_Q16 / 16;
    s->shading = mode;
}

/* Tiles a region with many small polygons and checks every pixel is written exactly once. */
static void check_tiling(unsigned nx, unsigned ny, double jitter, double x0, double x1, double y0,
                         double y1, shade_shading mode)
{
    host_mesh hm;
    grid_mesh(&hm, nx, ny, x0, x1, y0, y1, jitter);
    shade_scene s;
    shade_object o;
    flat_scene(&s, &o, &hm.mesh, mode);
    host_image img = {0};
    shade_stats st;
    assert_int_equal(fu_render(&s, SIZE, SIZE, SHADE_RGB888, &img, &st), SHADE_OK);
    /* the region's outline in pixels; a pixel belongs to it when its centre is in
     * [left, right) x [top, bottom) (the top-left rule for the outer edges too) */
    const double left = 128 + 256 * x0, right = 128 + 256 * x1;
    const double top = 128 - 256 * y1, bottom = 128 - 256 * y0;
    uint32_t expected = 0, wrong = 0;
    for (int y = 0; y < SIZE; y++)
        for (int x = 0; x < SIZE; x++) {
            const int inside = x + 0.5 >= left && x + 0.5 < right && y + 0.5 >= top && y + 0.5 < bottom;
            uint8_t px[3];
            image_rgb(&img, (uint32_t)x, (uint32_t)y, px);
            const int covered = px[0] != 0 || px[1] != 0 || px[2] != 0;
            expected += (uint32_t)inside;
            wrong += (uint32_t)(inside != covered);
        }
    print_message("%ux%u cells (%u polygons), jitter %.2f: %u pixels expected, %u covered, "
                  "%u visited by spans, %u wrong\n",
                  nx, ny, hm.mesh.polygon_count, jitter, expected, st.pixels_covered, st.span_pixels, wrong);
    assert_int_equal(wrong, 0);                       /* no cracks, nothing outside */
    assert_int_equal(st.pixels_covered, expected);
    assert_int_equal(st.span_pixels, st.pixels_covered); /* no pixel written twice */
    image_free(&img);
    shapes_free(&hm);
}

/* The same tiling drawn twice, as two objects in one place: the second's spans all land on
 * the first's pixels and lose the depth test, so the spans visit every pixel twice and cover
 * each once (the stats' tested and untested spans both counted). */
static void test_overdraw_counted(void **state)
{
    (void)state;
    const shade_shading modes[] = {SHADE_FLAT, SHADE_GOURAUD, SHADE_PHONG};
    for (unsigned m = 0; m < 3; m++) {
        host_mesh hm;
        grid_mesh(&hm, 6, 5, -0.3, 0.35, -0.25, 0.3, 0.3);
        shade_scene s;
        shade_object o[2];
        flat_scene(&s, &o[0], &hm.mesh, modes[m]);
        o[1] = o[0];
        s.objects = o;
        s.object_count = 2;
        host_image img = {0};
        shade_stats st;
        assert_int_equal(fu_render(&s, SIZE, SIZE, SHADE_RGB565, &img, &st), SHADE_OK);
        uint32_t expected = 0;
        for (int y = 0; y < SIZE; y++)
            for (int x = 0; x < SIZE; x++)
                expected += x + 0.5 >= 128 + 256 * -0.3 && x + 0.5 < 128 + 256 * 0.35 && y + 0.5 >= 128 - 256 * 0.3 &&
                            y + 0.5 < 128 - 256 * -0.25;
        assert_int_equal(st.pixels_covered, expected);
        assert_int_equal(st.span_pixels, 2 * expected);
        image_free(&img);
        shapes_free(&hm);
    }
}

static void test_crack_free_random_tiling(void **state)
{
    (void)state;
    for (int trial = 0; trial < 6; trial++)
        /* jitter up to 0.2 of a cell keeps every cell convex, so no two polygons overlap */
        check_tiling(40 + 7u * (unsigned)trial, 30 + 5u * (unsigned)trial, 0.2, -0.41, 0.43, -0.38, 0.40,
                     trial & 1 ? SHADE_GOURAUD : SHADE_FLAT);
}

static void test_vertices_on_pixel_centres(void **state)
{
    (void)state;
    /* a 10-pixel grid whose every vertex lies exactly on a pixel centre (eye x = (k - 127.5)/256):
     * every edge passes through centres, so only the tie rules decide */
    check_tiling(20, 20, 0.0, -107.5 / 256, 92.5 / 256, -97.5 / 256, 102.5 / 256, SHADE_FLAT);
    /* and exactly on pixel corners */
    check_tiling(16, 12, 0.0, -100.0 / 256, 92.0 / 256, -80.0 / 256, 64.0 / 256, SHADE_GOURAUD);
}

static void test_tiny_polygons(void **state)
{
    (void)state;
    /* cells of a fifth of a pixel: most polygons cover no pixel centre at all */
    check_tiling(200, 150, 0.2, -0.2, -0.2 + 40.0 / 256, 0.1, 0.1 + 30.0 / 256, SHADE_GOURAUD);
    /* over 65535 polygons: the renderer's polygon links switch from 16 to 32 bits */
    check_tiling(300, 150, 0.2, -0.3, -0.3 + 90.0 / 256, -0.2, -0.2 + 45.0 / 256, SHADE_FLAT);
}

static void test_concave_even_odd(void **state)
{
    (void)state;
    /* a U shape (concave 8-gon) in eye space: its notch must stay empty */
    /* vertices on whole pixels (eye k / 256), so the exact area is known: 152^2 - 52 * 102 */
    static const double u[8][2] = {{-76, -76}, {76, -76}, {76, 76}, {26, 76},
                                   {26, -26},  {-26, -26}, {-26, 76}, {-76, 76}};
    shade_vec3 pos[8];
    shade_vec3_q14 nrm[8];
    uint16_t idx[8];
    for (int i = 0; i < 8; i++) {
        pos[i] = (shade_vec3){shapes_q16(u[i][0] / 256), shapes_q16(u[i][1] / 256), -SHADE_ONE_Q16};
        nrm[i] = (shade_vec3_q14){0, 0, SHADE_ONE_Q14};
        idx[i] = (uint16_t)i;
    }
    const shade_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 8, .polygon_count = 1, .poly_size = 8};
    shade_scene s;
    shade_object o;
    flat_scene(&s, &o, &m, SHADE_FLAT);
    host_image img = {0};
    shade_stats st;
    assert_int_equal(fu_render(&s, SIZE, SIZE, SHADE_RGB888, &img, &st), SHADE_OK);
    ref_image ref;
    assert_true(ref_render(&s, SIZE, SIZE, &ref));
    uint32_t diff = 0, count = 0;
    for (int y = 0; y < SIZE; y++)
        for (int x = 0; x < SIZE; x++) {
            uint8_t px[3];
            image_rgb(&img, (uint32_t)x, (uint32_t)y, px);
            const int cov = px[0] | px[1] | px[2];
            diff += (uint32_t)((cov != 0) != (ref.covered[(size_t)y * SIZE + (size_t)x] != 0));
            count += cov != 0;
        }
    uint8_t notch[3], arm[3];
    image_rgb(&img, 128, 77, notch); /* eye (0, 0.2): inside the notch */
    image_rgb(&img, 77, 77, arm);    /* eye (-0.2, 0.2): the left arm */
    assert_int_equal(notch[0] | notch[1] | notch[2], 0);
    assert_true(arm[0] != 0);
    /* area: 0.6 x 0.6 minus 0.2 x 0.4, times 256^2 pixels per unit^2 */
    print_message("U shape: %u pixels covered (area 17800), %u differ from the reference\n", count, diff);
    assert_int_equal(diff, 0);
    assert_int_equal(count, 152 * 152 - 52 * 102);
    ref_free(&ref);
    image_free(&img);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crack_free_random_tiling),
        cmocka_unit_test(test_overdraw_counted),
        cmocka_unit_test(test_vertices_on_pixel_centres),
        cmocka_unit_test(test_tiny_polygons),
        cmocka_unit_test(test_concave_even_odd),
    };
    return cmocka_run_group_tests_name("raster", tests, NULL, NULL);
}
