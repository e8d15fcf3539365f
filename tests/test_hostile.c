/* test_hostile.c - geometry that tries to break the renderer: polygons through the near plane
 * and behind the camera, a million pixels off screen, slivers, zero area, repeated vertices,
 * the largest coordinates, undersized work areas, failing sinks, random garbage scenes.
 * Nothing may crash, write outside a row or do anything undefined (this suite also runs under
 * ASan + UBSan); where there is a right answer the float reference gives it. */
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

#define W 96
#define H 64

static uint64_t rng_state = 0xA4093822299F31D0u;
static uint64_t rnd(void) { return tu_rand64(&rng_state); }

/* A sink that checks the row contract and counts calls. */
typedef struct checker {
    int begun, ended;
    uint32_t rows, errors;
    int fail_at_row; /* -1: never */
} checker;

static int ck_begin(void *u, uint16_t w, uint16_t h, shade_format f)
{
    checker *c = u;
    c->errors += (uint32_t)(c->begun || w != W || h != H || f != SHADE_RGB565);
    c->begun = 1;
    return 0;
}

static int ck_row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    checker *c = u;
    c->errors += (uint32_t)(!c->begun || c->ended || y != c->rows || w != W || !px);
    if ((int)y == c->fail_at_row)
        return 7;
    c->rows++;
    return 0;
}

static int ck_end(void *u)
{
    checker *c = u;
    c->errors += (uint32_t)(c->rows != H);
    c->ended = 1;
    return 0;
}

typedef struct tri_scene {
    shade_scene s;
    shade_object o;
    shade_light light;
    shade_vec3 pos[64];
    shade_vec3_q14 nrm[64];
    uint16_t idx[64];
    shade_mesh m;
} tri_scene;

/* n triangles from eye-space corners (doubles), normals towards the viewer, Gouraud. */
static void make_tris(tri_scene *t, const double (*p)[3], unsigned n_tris, uint32_t flags)
{
    memset(t, 0, sizeof *t);
    for (unsigned i = 0; i < 3 * n_tris; i++) {
        t->pos[i] = (shade_vec3){shapes_q16(p[i][0]), shapes_q16(p[i][1]), shapes_q16(p[i][2])};
        t->nrm[i] = (shade_vec3_q14){(int16_t)(i * 1000 % 9000), 3000, 14000};
        t->idx[i] = (uint16_t)i;
    }
    t->m = (shade_mesh){.positions = t->pos, .normals = t->nrm, .indices = t->idx, .vertex_count = 3 * n_tris,
                        .polygon_count = n_tris, .poly_size = 3};
    t->o.mesh = &t->m;
    t->o.model = shade_transform_identity();
    t->o.material = scene_material(0.9, 0.7, 0.4, 0.2, 0.8, 0.0, 1);
    t->light = (shade_light){SHADE_LIGHT_DIRECTIONAL, {0, 0, SHADE_ONE_Q16}, {SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16}};
    t->s.objects = &t->o;
    t->s.object_count = 1;
    t->s.lights = &t->light;
    t->s.light_count = 1;
    t->s.ambient = (shade_rgb){SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16};
    t->s.background[0] = 255, t->s.background[2] = 255;
    t->s.camera.view = shade_transform_identity();
    t->s.camera.tan_half_x = SHADE_ONE_Q16 * 3 / 4;
    t->s.camera.tan_half_y = SHADE_ONE_Q16 / 2;
    t->s.camera.near = SHADE_ONE_Q16 / 10;
    t->s.shading = SHADE_GOURAUD;
    t->s.flags = flags;
}

/* Renders through the checking sink; returns status, fills stats. */
static shade_status render_checked(const shade_scene *s, shade_stats *st, checker *c)
{
    shade_work_dims d;
    shade_scene_dims(s, W, H, SHADE_RGB565, &d);
    const size_t bytes = shade_work_size(&d);
    void *work = aligned_alloc(8, (bytes + 7) & ~(size_t)7);
    assert_non_null(work);
    const shade_sink sink = {c, ck_begin, ck_row, ck_end};
    const shade_target t = {W, H, SHADE_RGB565, &sink};
    const shade_status r = shade_render(s, &t, work, bytes, st);
    free(work);
    return r;
}

/* Compares with the float reference in RGB888: coverage and colour. */
static void against_reference(const shade_scene *s, uint32_t *covered)
{
    host_image img = {0};
    shade_stats st;
    assert_int_equal(fu_render(s, W, H, SHADE_RGB888, &img, &st), SHADE_OK);
    ref_image ref;
    assert_true(ref_render_given_normals(s, W, H, &ref)); /* make_tris sets the normals */
    fu_compare c;
    fu_compare_frames(&img, &ref, 1, &c);
    print_message("  covered %u (ref %u), coverage mismatch %u, boundary colour %u, max diff %u, "
                  "clipped %u\n", c.covered_fixed, c.covered_ref, c.coverage_mismatch, c.boundary_diff,
                  c.max_diff, st.polygons_clipped);
    assert_true(c.coverage_mismatch + c.boundary_diff <= 2 + c.covered_ref / 500);
    assert_true(c.max_diff <= 1);
    *covered = c.covered_fixed;
    ref_free(&ref);
    image_free(&img);
}

static void test_near_plane_crossing(void **state)
{
    (void)state;
    /* a floor running from far in front of the camera to behind it, and a wall pierced by the
     * near plane: both must be cut at z = -near with their intensities interpolated at the cut */
    static const double p[][3] = {
        {3, -1, -8}, {-3, -1, -8}, {0, -1, 4},        /* floor, apex behind the eye */
        {-0.5, 0.2, 1}, {0.5, 0.4, -3}, {-0.2, 0.9, -2}, /* one vertex behind */
    };
    tri_scene t;
    make_tris(&t, p, 2, 0);
    uint32_t covered;
    against_reference(&t.s, &covered);
    assert_true(covered > 500);
    checker c = {0, 0, 0, 0, -1};
    shade_stats st;
    assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
    assert_int_equal(st.polygons_clipped, 2);
    assert_int_equal(c.errors, 0);
}

static void test_behind_camera(void **state)
{
    (void)state;
    static const double p[][3] = {{-1, -1, 2}, {1, -1, 2}, {0, 1, 3}, {-1, -1, 0.05}, {1, -1, 0.05}, {0, 1, 0.01}};
    tri_scene t;
    make_tris(&t, p, 2, SHADE_NO_CULL);
    checker c = {0, 0, 0, 0, -1};
    shade_stats st;
    assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
    assert_int_equal(st.pixels_covered, 0);
    assert_int_equal(st.polygons_drawn, 0);
    assert_int_equal(c.rows, H);
    assert_int_equal(c.errors, 0);
}

static void test_far_off_screen(void **state)
{
    (void)state;
    /* at z = -1 one eye unit is 64 pixels across: 1e6 pixels is 15625 units */
    static const double p[][3] = {
        {15625, 0, -1}, {15626, 0, -1}, {15625.5, 1, -1},       /* 10^6 pixels right */
        {-15000, -9000, -1}, {-14999, -9000, -1}, {-14999, -8999, -1}, /* far up-left */
        {-15000, -0.3, -1}, {15000, -0.2, -1}, {0, 0.25, -1},    /* a huge sliver through the screen */
    };
    tri_scene t;
    make_tris(&t, p, 3, SHADE_NO_CULL);
    uint32_t covered;
    against_reference(&t.s, &covered);
    assert_true(covered > 0); /* only the sliver through the middle shows */
    checker c = {0, 0, 0, 0, -1};
    shade_stats st;
    assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
    assert_int_equal(c.errors, 0);
    assert_true(st.polygons_clipped >= 1);
}

static void test_slivers_and_degenerates(void **state)
{
    (void)state;
    static const double p[][3] = {
        {-0.5, -0.3, -1}, {0.5, -0.3001, -1}, {0.5, -0.2999, -1}, /* a needle */
        {-0.2, 0.1, -1}, {0.1, 0.1, -1}, {0.4, 0.1, -1},          /* collinear: zero area */
        {0.2, 0.2, -1}, {0.2, 0.2, -1}, {0.2, 0.2, -1},           /* one point */
        {-0.3, 0.3, -1}, {0.0, 0.3, -1}, {-0.3, 0.3, -1},         /* repeated vertex */
    };
    tri_scene t;
    make_tris(&t, p, 4, SHADE_NO_CULL);
    t.idx[11] = 9; /* the fourth triangle names vertex 9 twice */
    uint32_t covered;
    against_reference(&t.s, &covered);
    checker c = {0, 0, 0, 0, -1};
    shade_stats st;
    assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
    assert_int_equal(c.errors, 0);
    assert_true(st.polygons_skipped >= 3);
}

/* Normals a caller gives at any length, from one unit in the last place to 2 sqrt 3 (the mesh
 * API asks for unit ones): each is taken for its direction, as the float reference takes it,
 * in every mode and through each lighting path (a matte Gouraud mesh is lit in its own
 * space, where a long normal once wrapped the squared length and a short one overflowed). */
static void test_non_unit_normals(void **state)
{
    (void)state;
    static const double p[][3] = {
        {-1.2, -0.8, -2}, {0, -0.8, -2}, {0, 0, -2},  {-1.2, -0.8, -2}, {0, 0, -2},  {-1.2, 0, -2},
        {0, -0.8, -2},    {1.2, -0.8, -2}, {1.2, 0, -2}, {0, -0.8, -2},  {1.2, 0, -2}, {0, 0, -2},
        {-1.2, 0, -2},    {0, 0, -2},    {0, 0.8, -2}, {-1.2, 0, -2},  {0, 0.8, -2}, {-1.2, 0.8, -2},
        {0, 0, -2},       {1.2, 0, -2},  {1.2, 0.8, -2}, {0, 0, -2},    {1.2, 0.8, -2}, {0, 0.8, -2},
    };
    static const double scale[] = {1.0 / 16384, 7.0 / 16384, 0.01, 0.3, 1.3, 1.99};
    for (int trial = 0; trial < 24; trial++) {
        tri_scene t;
        make_tris(&t, p, 8, 0);
        for (int i = 0; i < 24; i++) { /* a direction towards the viewer's side, at a length */
            double d[3] = {(double)(rnd() % 2001) / 1000 - 1, (double)(rnd() % 2001) / 1000 - 1, 0.3 + (double)(rnd() % 1000) / 1000};
            const double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            const double k = scale[(unsigned)(i + trial) % 6] * 16384 / len;
            int16_t q[3];
            for (int c = 0; c < 3; c++) {
                const double v = floor(d[c] * k + 0.5);
                q[c] = (int16_t)(v > 32767 ? 32767 : v < -32768 ? -32768 : v);
            }
            if (q[2] == 0)
                q[2] = 1; /* no zero normal: it has no direction */
            t.nrm[i] = (shade_vec3_q14){q[0], q[1], q[2]};
        }
        t.nrm[trial] = (shade_vec3_q14){32767, 32767, 32767}; /* the longest there is */
        t.s.shading = (shade_shading)(trial % 3);
        t.o.material.specular = trial % 6 < 3 ? 0 : SHADE_ONE_Q16 / 2; /* matte, then shiny */
        t.o.material.shininess = 8;
        t.light.vec = (shade_vec3){SHADE_ONE_Q16 / 2, SHADE_ONE_Q16 / 3, SHADE_ONE_Q16};
        uint32_t covered;
        against_reference(&t.s, &covered);
        assert_true(covered > W * H / 3);
    }
}

/* Renders s (make_tris' background) in RGB888: its covered pixels added to *lit, and how
 * many of them have a channel outside [lo, hi]. */
static uint32_t covered_outside(const shade_scene *s, uint8_t lo, uint8_t hi, uint32_t *lit)
{
    host_image img = {0};
    shade_stats st;
    assert_int_equal(fu_render(s, W, H, SHADE_RGB888, &img, &st), SHADE_OK);
    uint32_t out = 0;
    for (uint32_t i = 0; i < (uint32_t)W * H; i++) {
        const uint8_t *px = img.pixels + 3 * i;
        if (px[0] == 255 && px[1] == 0 && px[2] == 255)
            continue; /* the background */
        for (int c = 0; c < 3; c++)
            if (px[c] < lo || px[c] > hi) {
                out++;
                break;
            }
        ++*lit;
    }
    image_free(&img);
    return out;
}

/* Phong's general model (a point light) where a triangle's vertex normals point opposite
 * ways, so that the interpolated normal passes through zero length inside it, with the
 * largest diffuse coefficient: a normal a few units in the last place long once had its
 * length read short, N.L came out past 1, and the product overflowed (a pixel went black).
 * No covered pixel may fall below the ambient term, pass the model's N.L = 1, or take an
 * undefined product (UBSan). */
static void test_vanishing_normals(void **state)
{
    (void)state;
    static const double p[][3] = {{-1.4, -1.0, -2}, {1.4, -1.0, -2}, {1.4, 1.0, -2}, {-1.4, -1.0, -2}, {1.4, 1.0, -2}, {-1.4, 1.0, -2}};
    uint32_t bad = 0, lit = 0;
    for (int trial = 0; trial < 128; trial++) {
        const int strong = trial < 64; /* the largest coefficient, then half of full scale */
        tri_scene t;
        make_tris(&t, p, 2, 0);
        /* one direction a little off axis, and its opposite, in turn */
        const int16_t nx = (int16_t)((int)(rnd() % 2001) - 1000), ny = (int16_t)((int)(rnd() % 2001) - 1000);
        for (int i = 0; i < 6; i++) {
            const int16_t sg = (int16_t)((i + trial) % 2 ? 1 : -1);
            t.nrm[i] = (shade_vec3_q14){(int16_t)(sg * nx), (int16_t)(sg * ny), (int16_t)(sg * 16300)};
        }
        for (int i = 0; i < 6; i++)
            t.pos[i].x += (int32_t)(rnd() % 4096); /* the zero crossing lands anywhere */
        t.s.shading = SHADE_PHONG;
        const shade_q16 il = strong ? 4 * SHADE_ONE_Q16 : SHADE_ONE_Q16 / 2;
        t.light = (shade_light){SHADE_LIGHT_POINT, {0, 0, 0}, {il, il, il}};
        t.o.material = scene_material(1.0, 1.0, 1.0, 0.1, 1.0, 0.0, 1); /* kd C Il past the largest coefficient */
        t.s.ambient = (shade_rgb){SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16};
        /* ambient 0.1 of 255; with half of full scale, 0.1 + 0.5 N.L at most */
        bad += covered_outside(&t.s, 25, strong ? 255 : 154, &lit);
    }
    print_message("  %u pixels drawn, %u below the ambient term or past N.L = 1\n", lit, bad);
    assert_true(lit > 128u * W * H / 2);
    assert_int_equal(bad, 0);
}

/* Phong on needles 2,000 pixels long that end in a column of pixel centres: the apex far
 * above the frame a sixteenth of a pixel or two to the right of the column, the base a
 * vertical edge on it (a left edge, so its centres are covered: the top-left rule), each
 * corner's normal its own. Their normals' gradients pass the range set-up allows and are
 * cut to it, so at the few covered centres the plane strays far past [-1, 1] (the libFuzzer
 * scene harness found one at 1.8), where the fast model's squared length wrapped and its
 * products overflowed. No pixel may fall below the ambient term or pass the model's
 * brightest (nor take an undefined step: UBSan). */
static void test_phong_needles(void **state)
{
    (void)state;
    uint32_t bad = 0, lit = 0;
    for (int trial = 0; trial < 200; trial++) {
        tri_scene t;
        static const double zero[63][3];
        make_tris(&t, zero, 21, 0);
        for (int i = 0; i < 21; i++) {
            /* screen q4: at z = -1 a q4 unit is 64 of q16_16 (W / 2 / tan_half_x = H / 2 /
             * tan_half_y = 64 pixels a unit), x from the left, y down from the top */
            const int32_t cx = 16 * (int32_t)(rnd() % W) + 8, row = (int32_t)(rnd() % (H - 6));
            const int32_t q[3][2] = {{cx + 1 + (int32_t)(rnd() % 3), -30000 - (int32_t)(rnd() % 2000)},
                                     {cx, 16 * row + 8 - (int32_t)(rnd() % 8)},
                                     {cx, 16 * (row + 4) + 9 + (int32_t)(rnd() % 8)}};
            for (int k = 0; k < 3; k++) {
                t.pos[3 * i + k] = (shade_vec3){64 * (q[k][0] - 16 * W / 2), 64 * (16 * H / 2 - q[k][1]), -SHADE_ONE_Q16};
                double d[3], len = 0;
                for (int j = 0; j < 3; j++) {
                    d[j] = (double)(rnd() % 2001) / 1000 - 1;
                    len += d[j] * d[j];
                }
                len = sqrt(len) + 1e-9;
                t.nrm[3 * i + k] = (shade_vec3_q14){(int16_t)(d[0] / len * 16383), (int16_t)(d[1] / len * 16383),
                                                    (int16_t)(d[2] / len * 16383)};
            }
        }
        t.s.shading = SHADE_PHONG;
        t.s.flags = SHADE_NO_CULL;
        t.light = (shade_light){trial % 2 ? SHADE_LIGHT_POINT : SHADE_LIGHT_DIRECTIONAL, {0, 0, SHADE_ONE_Q16},
                                {SHADE_ONE_Q16 / 2, SHADE_ONE_Q16 / 2, SHADE_ONE_Q16 / 2}};
        t.o.material = scene_material(1.0, 1.0, 1.0, 0.1, 1.0, 0.6, 8); /* 0.1 + 0.5 N.L + 0.3 (R.V)^8 */
        bad += covered_outside(&t.s, 25, 231, &lit); /* 0.1 and 0.9 of 255, less and more a step */
    }
    print_message("  %u needle pixels, %u outside the model's range\n", lit, bad);
    assert_true(lit > 5000);
    assert_int_equal(bad, 0);
}

static void test_maximal_coordinates(void **state)
{
    (void)state;
    tri_scene t;
    static const double p[][3] = {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}, {0, 0, -1}, {1, 0, -1}, {0, 1, -1}};
    make_tris(&t, p, 2, SHADE_NO_CULL);
    const int32_t ext[] = {INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN, 0, INT32_MIN};
    for (int i = 0; i < 6; i++) {
        t.pos[i].x = ext[i];
        t.pos[i].y = ext[(i + 2) % 6];
        t.pos[i].z = ext[(i + 4) % 6];
    }
    t.o.model.scale = 256 * SHADE_ONE_Q16;
    t.o.model.move = (shade_vec3){INT32_MAX, INT32_MIN, INT32_MAX};
    for (int trial = 0; trial < 4; trial++) {
        checker c = {0, 0, 0, 0, -1};
        shade_stats st;
        t.s.shading = (shade_shading)(trial % 3);
        t.s.camera.near = trial == 3 ? 16 : SHADE_ONE_Q16;
        assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
        assert_int_equal(c.errors, 0);
        assert_int_equal(c.rows, H);
    }
}

static void test_work_area_and_errors(void **state)
{
    (void)state;
    host_scene hs;
    assert_true(scene_reference(&hs, SHADE_GOURAUD));
    shade_work_dims d;
    shade_scene_dims(&hs.scene, W, H, SHADE_RGB565, &d);
    d.edges = d.drawn = 0; /* no room for the drawn list or a record: the fixed part alone */
    const size_t fixed = shade_work_size(&d);
    void *work = aligned_alloc(8, (shade_work_size(&(shade_work_dims){W, H, d.vertices, d.polygons, 4000, 1, SHADE_GOURAUD, SHADE_RGB565, d.polygons}) + 7) & ~(size_t)7);
    assert_non_null(work);
    checker c = {0, 0, 0, 0, -1};
    const shade_sink sink = {&c, ck_begin, ck_row, ck_end};
    const shade_target t = {W, H, SHADE_RGB565, &sink};
    shade_stats st;
    /* too small for the fixed part, then too small for the edges: nothing reaches the sink */
    assert_int_equal(shade_render(&hs.scene, &t, work, fixed - 1, &st), SHADE_ERR_WORK);
    assert_int_equal(shade_render(&hs.scene, &t, work, fixed, &st), SHADE_ERR_EDGES);
    assert_true(st.edges_needed > 0);
    assert_int_equal(c.begun, 0);
    /* the drawn list without the records is still too little, a byte less than the need too */
    d.drawn = st.polygons_drawn;
    const size_t list_only = shade_work_size(&d);
    assert_true(list_only > fixed);
    assert_int_equal(shade_render(&hs.scene, &t, work, list_only, &st), SHADE_ERR_EDGES);
    d.edges = st.edges_needed;
    assert_int_equal(shade_render(&hs.scene, &t, work, shade_work_size(&d) - 1, &st), SHADE_ERR_EDGES);
    assert_int_equal(c.begun, 0);
    /* exactly the measured need is enough */
    const uint32_t needed = st.edges_needed;
    assert_int_equal(shade_render(&hs.scene, &t, work, shade_work_size(&d), &st), SHADE_OK);
    assert_int_equal(st.edges_needed, needed);
    assert_int_equal(c.rows, H);
    assert_int_equal(c.errors, 0);
    /* a dry run measures without a sink */
    const shade_target dry = {W, H, SHADE_RGB565, NULL};
    assert_int_equal(shade_render(&hs.scene, &dry, work, fixed, &st), SHADE_ERR_EDGES);
    /* a sink that fails stops the frame and says so */
    checker f = {0, 0, 0, 0, 5};
    const shade_sink fs = {&f, ck_begin, ck_row, ck_end};
    const shade_target ft = {W, H, SHADE_RGB565, &fs};
    assert_int_equal(shade_render(&hs.scene, &ft, work, shade_work_size(&d), &st), SHADE_ERR_SINK);
    assert_int_equal(f.rows, 5);
    assert_int_equal(f.ended, 0);
    /* bad arguments */
    assert_int_equal(shade_render(NULL, &t, work, fixed, &st), SHADE_ERR_ARGS);
    assert_int_equal(shade_render(&hs.scene, &t, (uint8_t *)work + 1, fixed, &st), SHADE_ERR_ARGS);
    shade_scene bad = hs.scene;
    bad.camera.near = 0;
    assert_int_equal(shade_render(&bad, &t, work, fixed, &st), SHADE_ERR_ARGS);
    bad = hs.scene;
    bad.camera.tan_half_x = -5;
    assert_int_equal(shade_render(&bad, &t, work, fixed, &st), SHADE_ERR_ARGS);
    const shade_target zero = {0, H, SHADE_RGB565, &sink};
    assert_int_equal(shade_render(&hs.scene, &zero, work, fixed, &st), SHADE_ERR_ARGS);
    const shade_target badfmt = {W, H, (shade_format)9, &sink};
    assert_int_equal(shade_render(&hs.scene, &badfmt, work, fixed, &st), SHADE_ERR_ARGS);
    /* an index out of range is refused before anything is drawn: the first polygon's, and the
     * last polygon's (the polygon pass checks them as it goes, before the sink hears of the
     * frame) */
    checker m = {0, 0, 0, 0, -1};
    const shade_sink ms = {&m, ck_begin, ck_row, ck_end};
    const shade_target mt = {W, H, SHADE_RGB565, &ms};
    const uint32_t last = 3 * hs.meshes[0].mesh.polygon_count - 1;
    const uint16_t keep = hs.meshes[0].indices[last];
    hs.meshes[0].indices[last] = 60000;
    assert_int_equal(shade_render(&hs.scene, &mt, work, shade_work_size(&d), &st), SHADE_ERR_MESH);
    hs.meshes[0].indices[last] = (uint16_t)hs.meshes[0].mesh.vertex_count;
    assert_int_equal(shade_render(&hs.scene, &mt, work, shade_work_size(&d), &st), SHADE_ERR_MESH);
    hs.meshes[0].indices[last] = keep;
    hs.meshes[0].indices[17] = 60000;
    assert_int_equal(shade_render(&hs.scene, &mt, work, shade_work_size(&d), &st), SHADE_ERR_MESH);
    assert_int_equal(m.begun, 0);
    assert_int_equal(m.rows, 0);
    assert_string_equal(shade_status_text(SHADE_ERR_MESH), "invalid mesh (bad polygon size or index out of range)");
    free(work);
    scene_free(&hs);
}

/* Random triangles with random 32-bit coordinates and random cameras. */
static void test_random_garbage(void **state)
{
    (void)state;
    uint32_t drawn = 0;
    for (int frame = 0; frame < 1500; frame++) {
        tri_scene t;
        static const double zero[63][3];
        make_tris(&t, zero, 21, (rnd() & 1) ? SHADE_NO_CULL : 0);
        const unsigned sh = (unsigned)(rnd() % 32);
        for (int i = 0; i < 63; i++) {
            t.pos[i].x = (int32_t)(uint32_t)rnd() >> sh;
            t.pos[i].y = (int32_t)(uint32_t)rnd() >> sh;
            t.pos[i].z = (int32_t)(uint32_t)rnd() >> sh;
            t.nrm[i] = (shade_vec3_q14){(int16_t)rnd(), (int16_t)rnd(), (int16_t)rnd()};
            t.idx[i] = (uint16_t)(rnd() % 63);
        }
        t.s.shading = (shade_shading)(rnd() % 3);
        t.s.camera.near = 16 + (int32_t)(rnd() % (8 * SHADE_ONE_Q16));
        t.s.camera.tan_half_x = 256 + (int32_t)(rnd() % (64 * SHADE_ONE_Q16));
        t.s.camera.tan_half_y = 256 + (int32_t)(rnd() % (64 * SHADE_ONE_Q16));
        t.o.model.rot = shade_mat3_rotate((int)(rnd() % 3), (uint32_t)rnd());
        t.light.kind = (rnd() & 1) ? SHADE_LIGHT_POINT : SHADE_LIGHT_DIRECTIONAL;
        t.light.vec = (shade_vec3){(int32_t)(uint32_t)rnd() >> sh, (int32_t)(uint32_t)rnd(), 7};
        t.o.material.specular = (int32_t)(rnd() % 70000);
        t.o.material.shininess = (uint16_t)(rnd() % 2000);
        t.s.flags |= (rnd() & 1) ? SHADE_LOCAL_VIEWER : 0;
        checker c = {0, 0, 0, 0, -1};
        shade_stats st;
        assert_int_equal(render_checked(&t.s, &st, &c), SHADE_OK);
        assert_int_equal(c.errors, 0);
        assert_int_equal(c.rows, H);
        drawn += st.polygons_drawn;
    }
    print_message("1500 random frames: %u polygons reached the rasteriser\n", drawn);
    assert_true(drawn > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_near_plane_crossing),
        cmocka_unit_test(test_behind_camera),
        cmocka_unit_test(test_far_off_screen),
        cmocka_unit_test(test_slivers_and_degenerates),
        cmocka_unit_test(test_non_unit_normals),
        cmocka_unit_test(test_vanishing_normals),
        cmocka_unit_test(test_phong_needles),
        cmocka_unit_test(test_maximal_coordinates),
        cmocka_unit_test(test_work_area_and_errors),
        cmocka_unit_test(test_random_garbage),
    };
    return cmocka_run_group_tests_name("hostile", tests, NULL, NULL);
}
