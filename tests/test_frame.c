/* test_frame.c - whole frames against the float reference: every mode, several scenes and
 * sizes. Coverage must match except on polygon boundaries (under 0.2 % of covered pixels),
 * flat and Gouraud within 1 of 255 per channel, Phong within 2; the PSNR is printed. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "frame_util.h"
#include "scene.h"

static const char *const mode_name[3] = {"flat", "gouraud", "phong"};

/* A torus lit by a point light and a directional one, seen by a local viewer, so the per-pixel
 * light and view vectors are exercised. */
static int scene_torus_point(host_scene *hs, shade_shading mode, uint16_t w, uint16_t h)
{
    if (!scene_demo(hs, mode, w, h))
        return 0;
    hs->scene.objects = &hs->objects[1];
    hs->scene.object_count = 1;
    hs->objects[1].model.scale = shapes_q16(1.8);
    hs->lights[0].kind = SHADE_LIGHT_POINT;
    hs->lights[0].vec.x = shapes_q16(1.5);
    hs->lights[0].vec.y = shapes_q16(2.5);
    hs->lights[0].vec.z = shapes_q16(3.0);
    hs->scene.flags = SHADE_LOCAL_VIEWER;
    return 1;
}

typedef int (*scene_fn)(host_scene *, shade_shading, uint16_t, uint16_t);

static int scene_ref(host_scene *hs, shade_shading mode, uint16_t w, uint16_t h)
{
    (void)w;
    (void)h;
    return scene_reference(hs, mode);
}

static void check_scene(const char *name, scene_fn make, uint16_t w, uint16_t h)
{
    for (int m = 0; m < 3; m++) {
        host_scene hs;
        assert_true(make(&hs, (shade_shading)m, w, h));
        const uint8_t bg[3] = {255, 0, 255}; /* no material here shades to magenta */
        memcpy(hs.scene.background, bg, 3);
        host_image img = {0};
        shade_stats st;
        assert_int_equal(fu_render(&hs.scene, w, h, SHADE_RGB888, &img, &st), SHADE_OK);
        ref_image ref;
        assert_true(ref_render(&hs.scene, w, h, &ref));
        const uint32_t tolerance = m == SHADE_PHONG ? 2u : 1u;
        fu_compare c;
        fu_compare_frames(&img, &ref, tolerance, &c);
        /* boundary pixels: coverage differences and colour flips to the neighbouring polygon */
        const double mismatch =
            c.covered_ref ? 100.0 * (c.coverage_mismatch + c.boundary_diff) / c.covered_ref : 0;
        print_message("%-12s %4ux%-4u %-7s covered %7u (ref %7u) boundary mismatch %.4f%% "
                      "(%u coverage, %u colour)  max diff %u  PSNR %.1f dB\n",
                      name, w, h, mode_name[m], c.covered_fixed, c.covered_ref, mismatch,
                      c.coverage_mismatch, c.boundary_diff, c.max_diff, c.psnr);
        assert_true(c.covered_ref > 0);
        assert_true(mismatch < 0.2);
        assert_int_equal(st.pixels_covered, c.covered_fixed);
        assert_true(c.max_diff <= tolerance);
        ref_free(&ref);
        image_free(&img);
        scene_free(&hs);
    }
}

static void test_demo_scene(void **state)
{
    (void)state;
    check_scene("demo", scene_demo, 160, 128);
    check_scene("demo", scene_demo, 320, 240);
    check_scene("demo", scene_demo, 1024, 768);
}

static void test_reference_sphere(void **state)
{
    (void)state;
    check_scene("ref sphere", scene_ref, 320, 240);
    check_scene("ref sphere", scene_ref, 1024, 768);
}

/* The reference sphere tessellated 48 x 96 and seen at 160 x 120: most of its triangles cover
 * a pixel or two, so they take the tiny-triangle path (frame.h, tiny_rec). */
static int scene_fine_sphere(host_scene *hs, shade_shading mode, uint16_t w, uint16_t h)
{
    (void)w;
    (void)h;
    return scene_reference_sphere(hs, mode, 48, 96);
}

static void test_tiny_triangles(void **state)
{
    (void)state;
    check_scene("fine sphere", scene_fine_sphere, 160, 120);
    check_scene("fine sphere", scene_fine_sphere, 320, 240);
}

static void test_point_light_local_viewer(void **state)
{
    (void)state;
    check_scene("torus point", scene_torus_point, 320, 240);
    check_scene("torus point", scene_torus_point, 1024, 768);
}

/* A mesh's stored face normals (shade_face_normals) are what flat shading finds without
 * them, so the frame is the same byte for byte; and they are what it lights (a stored normal
 * turned round changes its polygon's colour). */
static void test_stored_face_normals(void **state)
{
    (void)state;
    for (int sc = 0; sc < 2; sc++)
        for (int fm = 0; fm < 2; fm++) {
            const shade_format fmt = fm ? SHADE_RGB565 : SHADE_RGB888;
            host_scene hs;
            assert_true(sc ? scene_reference(&hs, SHADE_FLAT) : scene_demo(&hs, SHADE_FLAT, 320, 240));
            host_image stored = {0}, found = {0}, turned = {0};
            assert_int_equal(fu_render(&hs.scene, 320, 240, fmt, &stored, NULL), SHADE_OK);
            for (unsigned i = 0; i < hs.mesh_count; i++) {
                assert_non_null(hs.meshes[i].mesh.face_normals);
                hs.meshes[i].mesh.face_normals = NULL;
            }
            assert_int_equal(fu_render(&hs.scene, 320, 240, fmt, &found, NULL), SHADE_OK);
            const size_t bytes = 320u * 240u * shade_format_bytes(fmt);
            assert_memory_equal(stored.pixels, found.pixels, bytes);
            for (unsigned i = 0; i < hs.mesh_count; i++) {
                host_mesh *hm = &hs.meshes[i];
                hm->mesh.face_normals = hm->face_normals;
                hm->mesh.face_offsets = NULL; /* the screen's test culls: these normals are not the mesh's */
                for (uint32_t p = 0; p < hm->mesh.polygon_count; p++)
                    hm->face_normals[p].x = (int16_t)-hm->face_normals[p].x, hm->face_normals[p].y = (int16_t)-hm->face_normals[p].y,
                    hm->face_normals[p].z = (int16_t)-hm->face_normals[p].z;
            }
            assert_int_equal(fu_render(&hs.scene, 320, 240, fmt, &turned, NULL), SHADE_OK);
            size_t differ = 0;
            for (size_t b = 0; b < bytes; b++)
                differ += stored.pixels[b] != turned.pixels[b];
            print_message("%s %s: stored and found face normals give the same frame; turned round, %zu bytes differ\n",
                          sc ? "sphere" : "demo", fm ? "rgb565" : "rgb888", differ);
            assert_true(differ > bytes / 20);
            image_free(&stored), image_free(&found), image_free(&turned);
            scene_free(&hs);
        }
}

/* Back faces found ahead by their stored normals (frame.h, shade__face_away) before any
 * vertex is placed: the frame is the one the screen's test alone gives (each mesh without
 * its stored normals), byte for byte, in every mode, and so are the counts of faces culled,
 * drawn and covered pixels. */
static void test_face_cull_frames(void **state)
{
    (void)state;
    for (int sc = 0; sc < 2; sc++)
        for (int mode = 0; mode < 3; mode++) {
            host_scene hs;
            assert_true(sc ? scene_reference(&hs, (shade_shading)mode) : scene_demo(&hs, (shade_shading)mode, 320, 240));
            host_image ahead = {0}, screen = {0};
            shade_stats sa, ss;
            assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_RGB565, &ahead, &sa), SHADE_OK);
            for (unsigned i = 0; i < hs.mesh_count; i++) {
                assert_non_null(hs.meshes[i].mesh.face_normals);
                hs.meshes[i].mesh.face_normals = NULL;
            }
            assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_RGB565, &screen, &ss), SHADE_OK);
            assert_memory_equal(ahead.pixels, screen.pixels, 320u * 240u * 2u);
            assert_int_equal(sa.polygons_culled, ss.polygons_culled);
            assert_int_equal(sa.polygons_drawn, ss.polygons_drawn);
            assert_int_equal(sa.pixels_covered, ss.pixels_covered);
            assert_true(sa.polygons_culled > 0);
            image_free(&ahead), image_free(&screen);
            scene_free(&hs);
        }
}

/* The three pixel formats carry the same frame: gray8 and RGB565 are RGB888 packed, each
 * checked against its formula written out here. Gouraud's RGB565 is the exception: its spans
 * step the channels in the fields' own units and round the intensity itself to the nearest
 * field value (not the 8-bit value first), so it is checked against the float reference's
 * unrounded intensities instead, and to be at most one field step from RGB888 packed. */
static void test_formats_agree(void **state)
{
    (void)state;
    for (int m = 0; m < 6; m++) { /* the demo, then the fine sphere (tiny triangles) */
        host_scene hs;
        const int mode = m % 3;
        assert_true(m < 3 ? scene_demo(&hs, (shade_shading)mode, 320, 240)
                          : scene_fine_sphere(&hs, (shade_shading)mode, 320, 240));
        host_image full = {0}, g = {0}, p = {0};
        assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_RGB888, &full, NULL), SHADE_OK);
        assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_GRAY8, &g, NULL), SHADE_OK);
        assert_int_equal(fu_render(&hs.scene, 320, 240, SHADE_RGB565, &p, NULL), SHADE_OK);
        ref_image ref;
        assert_true(ref_render(&hs.scene, 320, 240, &ref));
        unsigned checked = 0, nearest = 0, packed_differs = 0;
        double worst = 0;
        for (size_t i = 0; i < 320u * 240u; i++) {
            const uint8_t *c = full.pixels + 3 * i;
            /* RGB565 written out from its definition: each channel rounded to nearest,
             * floor(v * 31 / 255 + 1/2) and floor(v * 63 / 255 + 1/2), as RRRRRGGG GGGBBBBB,
             * most significant byte first (not from shade_pack_pixel, which it checks) */
            const unsigned r5 = (unsigned)floor(c[0] * 31 / 255.0 + 0.5), g6 = (unsigned)floor(c[1] * 63 / 255.0 + 0.5),
                           b5 = (unsigned)floor(c[2] * 31 / 255.0 + 0.5);
            const unsigned word = r5 * 2048 + g6 * 32 + b5, got = p.pixels[2 * i] * 256u + p.pixels[2 * i + 1];
            assert_int_equal(g.pixels[i], (c[0] * 77 + c[1] * 150 + c[2] * 29 + 128) >> 8);
            if (mode != SHADE_GOURAUD) {
                assert_int_equal(got, word);
                continue;
            }
            const unsigned field[3] = {got >> 11, (got >> 5) & 63u, got & 31u};
            const unsigned want[3] = {r5, g6, b5}, max[3] = {31, 63, 31};
            for (int k = 0; k < 3; k++) {
                assert_true(field[k] + 1 >= want[k] && field[k] <= want[k] + 1);
                packed_differs += field[k] != want[k];
            }
            if (!ref.covered[i] || ref.boundary[i])
                continue;
            for (int k = 0; k < 3; k++) {
                const double exact = ref.value[3 * i + (size_t)k] * max[k] / 255.0, err = fabs(field[k] - exact);
                worst = err > worst ? err : worst;
                nearest += field[k] == (unsigned)floor(exact + 0.5);
                checked++;
            }
        }
        if (mode == SHADE_GOURAUD) {
            print_message("gouraud RGB565: %u channels against the float intensities, %.3f%% rounded to the "
                          "nearest field value, worst %.3f of a step; %u differ from RGB888 packed\n",
                          checked, 100.0 * nearest / checked, worst, packed_differs);
            /* half a step of rounding plus the fixed-point intensity's own error (1/255) */
            assert_true(checked > 10000);
            assert_true(worst <= 0.5 + 63 / 255.0);
            assert_true(nearest > 0.99 * checked);
        }
        ref_free(&ref);
        image_free(&full);
        image_free(&g);
        image_free(&p);
        scene_free(&hs);
    }
}

/* RGB565 rounds to nearest: over every 8-bit value the channel's expansion back to 8 bits is
 * within half a 5- or 6-bit step, so the mean error is about 1/255 with no bias (truncation
 * was 2.5/255 darker on average for red and blue). */
static void test_rgb565_rounding(void **state)
{
    (void)state;
    double err_r = 0, bias_r = 0, err_g = 0;
    for (unsigned v = 0; v < 256; v++) {
        uint8_t px[2];
        shade_pack_pixel(px, SHADE_RGB565, v, v, v);
        const unsigned word = px[0] * 256u + px[1], r5 = word >> 11, g6 = (word >> 5) & 63u;
        const double back_r = r5 * 255.0 / 31, back_g = g6 * 255.0 / 63;
        assert_true(fabs(back_r - v) <= 255.0 / 31 / 2 + 1e-9);
        assert_true(fabs(back_g - v) <= 255.0 / 63 / 2 + 1e-9);
        err_r += fabs(back_r - v), bias_r += back_r - v, err_g += fabs(back_g - v);
    }
    print_message("RGB565: mean error red/blue %.2f, green %.2f, bias %.3f (of 255)\n", err_r / 256, err_g / 256,
                  bias_r / 256);
    assert_true(err_r / 256 < 2.1);
    assert_true(fabs(bias_r / 256) < 0.1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_demo_scene),
        cmocka_unit_test(test_reference_sphere),
        cmocka_unit_test(test_tiny_triangles),
        cmocka_unit_test(test_point_light_local_viewer),
        cmocka_unit_test(test_stored_face_normals),
        cmocka_unit_test(test_face_cull_frames),
        cmocka_unit_test(test_formats_agree),
        cmocka_unit_test(test_rgb565_rounding),
    };
    return cmocka_run_group_tests_name("frame", tests, NULL, NULL);
}
