/* test_stages.c - the renderer's stages on their own: the edge DDA (exact crossings and first
 * pixels over up to 4096 rows), triangle set-up (first pixel, planes), and the clipper (cuts at
 * the near plane and the guard band, attributes interpolated at the cut). Expected values come
 * from the formulas written out here, in exact integers or doubles. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "test_util.h"

#include "frame.h"
#include "illum.h"
#include "ref.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static int32_t rand_in(int32_t lo, int32_t hi)
{
    return (int32_t)(lo + (int64_t)(tu_rand64(&rng_state) % (uint64_t)((int64_t)hi - lo + 1))); /* in [lo, hi] */
}

static int64_t floor_div(int64_t n, int64_t d) /* d > 0 */
{
    return n >= 0 ? n / d : -((-n + d - 1) / d);
}

/* x of an edge at row r's centre is x0 + dx (16 r + 8 - y0) / dy; the DDA must hold it exactly
 * as xq + rem / dy, and its first pixel must be the least i with 16 i + 8 >= x. The pixel form
 * steps both ways (frame.h, pdda_step): the host's 64-bit add and a Cortex-M's words. */
static void test_dda_exact(void **state)
{
    (void)state;
    long rows_checked = 0;
    for (int trial = 0; trial < 2000; trial++) {
        const int32_t lim = 16 * (CLIP_PX + 4096);
        const int32_t y0 = rand_in(-16 * 64, 16 * 64), dy = trial < 50 ? 16 * 4096 : rand_in(1, 16 * 4096);
        const int32_t x0 = rand_in(-lim, lim), x1 = trial % 7 == 0 ? x0 : rand_in(-lim, lim);
        const int32_t y1 = y0 + dy, dx = x1 - x0;
        const int32_t r0 = first_row(y0), r1 = last_row(y1);
        if (r0 > r1)
            continue;
        const int32_t start = trial % 3 == 0 ? r0 + (r1 - r0) / 2 : r0; /* also from mid-edge */
        dda d;
        pdda pd, pw; /* pw steps in words, as a Cortex-M does (frame.h, pdda_step) */
        shade__dda_init(&d, x0, y0, x1, y1, start);
        shade__pdda_init(&pd, x0, y0, x1, y1, start);
        pw = pd;
        for (int32_t r = start; r <= r1; r++, rows_checked++) {
            const int64_t num = (int64_t)x0 * dy + (int64_t)dx * (16 * r + 8 - y0); /* x * dy */
            assert_true(d.rem < d.dy);
            assert_true((int64_t)d.xq * dy + d.rem == num);
            const int64_t want = -floor_div(-(num - 8 * (int64_t)dy), 16 * (int64_t)dy); /* ceil */
            assert_int_equal(dda_pixel(&d), want);
            /* the pixel form: p den + e = (x - 8) dy + den - 1 with den = 16 dy, e in [0, den) */
            assert_int_equal(pd.p, want);
            const uint32_t pden = pdda_den(&pd), pe = pdda_e(&pd);
            assert_true(pden == 16u * (uint32_t)dy && pe < pden);
            assert_true((int64_t)pd.p * pden + pe == num - 8 * (int64_t)dy + 16 * (int64_t)dy - 1);
            assert_true(pw.p == pd.p && pw.u == pd.u);
            dda_step(&d);
            const int32_t before = pd.p;
            const int carried = pdda_step(&pd);
            assert_int_equal(pd.p, before + pd.step + carried);
            assert_int_equal(pdda_step_words(&pw), carried);
        }
    }
    print_message("dda, pdda: %ld rows, every crossing and first pixel exact\n", rows_checked);
    assert_true(rows_checked > 100000);
}

/* The Cortex-M0's first pixel from the edge's step (frame.h, pdda_first_by_step) against
 * N = (xa - 8) dy + dx off + den - 1 divided out here, for a row's centre off < 16 below the
 * top: edges of every slope and height, tops anywhere within a pixel. */
static void test_pdda_by_step(void **state)
{
    (void)state;
    for (int trial = 0; trial < 1000000; trial++) {
        const int32_t lim = 16 * (CLIP_PX + 4096);
        const int32_t dy = trial % 5 == 0 ? rand_in(1, 32) : rand_in(1, 16 * 4096);
        const int32_t xa = rand_in(-lim, lim), xb = trial % 11 == 0 ? xa : rand_in(-lim, lim);
        const int32_t off = rand_in(0, 15), dx = xb - xa, den = 16 * dy;
        pdda d;
        d.step = (int32_t)floor_div(16 * (int64_t)dx, den);
        d.estep = (uint32_t)(16 * (int64_t)dx - (int64_t)d.step * den);
        d.bias = 0u - (uint32_t)den;
        const int32_t qa = (int32_t)floor_div(xa - 8, 16), ra = (xa - 8) - 16 * qa;
        pdda_first_by_step(&d, qa, ra, dy, off);
        const int64_t n = (int64_t)(xa - 8) * dy + (int64_t)dx * off + den - 1;
        if (d.p != floor_div(n, den) || (int64_t)pdda_e(&d) != n - floor_div(n, den) * den)
            fail_msg("xa %d dx %d dy %d off %d: p %d e %u", xa, dx, dy, off, d.p, pdda_e(&d));
    }
}

/* A frame just complete enough for set-up and clipping. */
static void make_frame(frame *f, shade_scene *s, uint16_t w, uint16_t h, shade_shading mode)
{
    memset(f, 0, sizeof *f);
    memset(s, 0, sizeof *s);
    s->camera.tan_half_x = SHADE_ONE_Q16;
    s->camera.tan_half_y = SHADE_ONE_Q16 * 3 / 4;
    s->camera.near = SHADE_ONE_Q16 / 4;
    s->shading = mode;
    f->s = s;
    f->w = w;
    f->h = h;
    f->nattr = shade__attrs_for(mode);
    f->clip_kx_q16 = (int64_t)s->camera.tan_half_x * 2 * CLIP_PX / w;
    f->clip_ky_q16 = (int64_t)s->camera.tan_half_y * 2 * CLIP_PX / h;
    f->proj_kx = shade__proj_scale(w, s->camera.tan_half_x);
    f->proj_ky = shade__proj_scale(h, s->camera.tan_half_y);
}

/* The frame's pixel format, and each channel's full scale as the raster steps it (as
 * shade__frame_start sets them). */
static void set_format(frame *f, shade_format fmt)
{
    f->format = fmt;
    for (int k = 0; k < 3; k++)
        f->chan_max[k] = (fmt == SHADE_RGB565 ? (k == 1 ? 63 : 31) : 255) * SHADE_ONE_Q16;
}

/* The plane through three vertices, evaluated in doubles. */
static double plane_at(const pvert *v, int k, double x, double y)
{
    const double x1 = v[1].x_q4 - v[0].x_q4, y1 = v[1].y_q4 - v[0].y_q4;
    const double x2 = v[2].x_q4 - v[0].x_q4, y2 = v[2].y_q4 - v[0].y_q4;
    const double a1 = (double)v[1].a[k] - v[0].a[k], a2 = (double)v[2].a[k] - v[0].a[k];
    const double den = x1 * y2 - x2 * y1;
    const double gx = (a1 * y2 - a2 * y1) / den, gy = (a2 * x1 - a1 * x2) / den;
    return v[0].a[k] + gx * (x - v[0].x_q4) + gy * (y - v[0].y_q4);
}

/* A random triangle on and around a 320x240 screen, its attributes in [0, amax]; 0 when it
 * is smaller than a few pixels (those are the tiny path's). */
static int random_triangle(pvert v[3], const int32_t amax[3])
{
    for (int k = 0; k < 3; k++) {
        v[k].x_q4 = rand_in(-16 * 100, 16 * 420);
        v[k].y_q4 = rand_in(-16 * 100, 16 * 340);
        v[k].z = (uint32_t)rand_in(DEPTH_MIN, DEPTH_MAX) << 16;
        for (int a = 0; a < 3; a++)
            v[k].a[a] = rand_in(0, amax[a]);
    }
    const int64_t area = (int64_t)(v[1].x_q4 - v[0].x_q4) * (v[2].y_q4 - v[0].y_q4) -
                         (int64_t)(v[2].x_q4 - v[0].x_q4) * (v[1].y_q4 - v[0].y_q4);
    return llabs(area) >= 16 * 16 * 4;
}

static void test_triangle_setup(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    _Alignas(8) uint8_t mem[256];
    tri_rec *t = (tri_rec *)(void *)mem;
    assert_true(shade__rec_stride(SHADE_GOURAUD) <= sizeof mem);
    double worst = 0;
    int made = 0;
    const int32_t full[3] = {INTENSITY_MAX, INTENSITY_MAX, INTENSITY_MAX};
    for (int trial = 0; trial < 3000; trial++) {
        pvert v[3];
        if (!random_triangle(v, full))
            continue;
        int32_t ymin = v[0].y_q4, ymax = v[0].y_q4;
        for (int k = 1; k < 3; k++)
            ymin = v[k].y_q4 < ymin ? v[k].y_q4 : ymin, ymax = v[k].y_q4 > ymax ? v[k].y_q4 : ymax;
        int32_t row = first_row(ymin);
        row = row < 0 ? 0 : row;
        if (row > last_row(ymax))
            continue;
        shade__tri_setup(&f, t, v, row);
        made++;
        /* the left edge's first pixel: the least i whose centre is at or right of the left
         * crossing, found here by testing pixel centres against the three edges */
        const double yc = 16.0 * row + 8;
        double xl = INFINITY;
        for (int k = 0; k < 3; k++) {
            const pvert *a = &v[k], *b = &v[(k + 1) % 3];
            const pvert *top = a->y_q4 < b->y_q4 ? a : b, *bot = a->y_q4 < b->y_q4 ? b : a;
            if (!(top->y_q4 <= yc && yc < bot->y_q4))
                continue;
            const double x = top->x_q4 + (double)(bot->x_q4 - top->x_q4) * (yc - top->y_q4) / (bot->y_q4 - top->y_q4);
            xl = x < xl ? x : xl;
        }
        assert_true(isfinite(xl));
        assert_int_equal(t->left.p, (int32_t)ceil((xl - 8) / 16));
        const double cx = 16.0 * t->left.p + 8;
        for (int a = 0; a < 3; a++) {
            const double want = plane_at(v, a, cx, yc);
            /* values wrap like the stepping; the plane at an off-triangle centre may be out of range */
            const double got = (double)(int32_t)(t->v[1 + (unsigned)a] - HALF_STEP); /* Gouraud's half step */
            if (want > INT32_MIN && want < INT32_MAX)
                worst = fmax(worst, fabs(got - want) / 65536.0);
            const double gx = plane_at(v, a, 16, 0) - plane_at(v, a, 0, 0);
            const double gy = plane_at(v, a, 0, 16) - plane_at(v, a, 0, 0);
            /* the gradients come from a reciprocal of the area (recip.h): rounded to nearest to
             * within a unit and 2^-29 of themselves */
            if (fabs(gx) < 1e9 && fabs(gy) < 1e9) {
                assert_true(fabs((int32_t)t->v[TRI_VALS(3) + 1 + (unsigned)a] - gx) <= 1.5 + fabs(gx) * 0x1p-29);
                /* per row: dy, and dx for each pixel of the left edge's floor step */
                const double inc = gy + gx * t->left.step;
                if (fabs(inc) < 1e9)
                    assert_true(fabs((int32_t)t->v[2 * TRI_VALS(3) + 1 + (unsigned)a] - inc) <= 1.5 * (1 + fabs((double)t->left.step)) + fabs(inc) * 0x1p-28);
            }
        }
    }
    print_message("triangle set-up: %d triangles, plane at the first pixel within %.5f output steps\n", made, worst);
    assert_true(made > 1000);
    assert_true(worst < 1.0 / 16);
}

#if TRI_RGB64
/* A host's Gouraud RGB565 triangle keeps its channels as one number (frame.h, TRI_RGB64): its
 * record's values, steps and row increments are the three channels' own at their places, as
 * the same triangle set up for RGB888 (where they stay three words) says, before and after the
 * switch to the lower short edge; and one that needs the clamp keeps three words. */
static void test_triangle_setup_rgb64(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    _Alignas(8) uint8_t m3[256], m1[256];
    tri_rec *t3 = (tri_rec *)(void *)m3, *t1 = (tri_rec *)(void *)m1;
    const unsigned nv = TRI_VALS(3);
    const int32_t max[3] = {31 * 65536, 63 * 65536, 31 * 65536};
    int packed = 0, kept = 0;
    for (int trial = 0; trial < 3000; trial++) {
        pvert v[3];
        if (!random_triangle(v, max))
            continue;
        const int32_t top = v[0].y_q4 < v[1].y_q4 ? (v[0].y_q4 < v[2].y_q4 ? v[0].y_q4 : v[2].y_q4)
                                                  : (v[1].y_q4 < v[2].y_q4 ? v[1].y_q4 : v[2].y_q4);
        const int32_t row = first_row(top) < 0 ? 0 : first_row(top);
        memset(m3, 0, sizeof m3), memset(m1, 0, sizeof m1);
        t3->h.y_last = t1->h.y_last = 239;
        f.format = SHADE_RGB888; /* three words; chan_max as RGB565's, so the clamp flags agree */
        f.chan_max[0] = max[0], f.chan_max[1] = max[1], f.chan_max[2] = max[2];
        shade__tri_setup(&f, t3, v, row);
        f.format = SHADE_RGB565;
        shade__tri_setup(&f, t1, v, row);
        assert_int_equal(t1->h.clamp, t3->h.clamp);
        for (int sw = 0; sw < 2; sw++) {
            if (t1->h.clamp) {
                assert_memory_equal(t1->v, t3->v, 3 * nv * sizeof(uint32_t));
            } else {
                for (unsigned g = 0; g < 3; g++) {
                    const uint32_t *a = t3->v + g * nv, *b = t1->v + g * nv;
                    assert_int_equal(b[0], a[0]); /* depth as before */
                    /* written out: b at 0, g at 21, r at 43, each signed, modulo 2^64 */
                    const uint64_t want = (uint64_t)(int64_t)(int32_t)a[1] * ((uint64_t)1 << 43) +
                                          (uint64_t)(int64_t)(int32_t)a[2] * ((uint64_t)1 << 21) +
                                          (uint64_t)(int64_t)(int32_t)a[3];
                    uint64_t got;
                    memcpy(&got, b + 1, 8);
                    assert_true(got == want);
                }
            }
            if (sw == 0 && t3->y_switch > row && t3->y_switch <= 239) { /* the switch, as the row reaches v1 */
                f.format = SHADE_RGB888;
                shade__tri_switch(&f, t3, t3->y_switch);
                f.format = SHADE_RGB565;
                shade__tri_switch(&f, t1, t1->y_switch);
            }
        }
        packed += !t1->h.clamp, kept += t1->h.clamp;
    }
    print_message("one-number set-up: %d triangles packed, %d clamped ones kept in three words\n", packed, kept);
    assert_true(packed > 1000 && kept > 100);
}
#endif

/* A triangle set up as plain (tri_rec's h.plain: the walker cuts none of its spans) has every
 * row's span inside the frame's columns, stepped as the walker steps it (span.c, tri_row) down
 * every row, across the switch; and many triangles that reach past either side are not. */
static void test_triangle_plain(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    set_format(&f, SHADE_RGB888);
    _Alignas(8) uint8_t mem[256];
    tri_rec *t = (tri_rec *)(void *)mem;
    const int32_t full[3] = {INTENSITY_MAX, INTENSITY_MAX, INTENSITY_MAX};
    int plain = 0, cut = 0, rows = 0;
    for (int trial = 0; trial < 20000; trial++) {
        pvert v[3];
        if (!random_triangle(v, full))
            continue;
        int32_t ymin = v[0].y_q4, ymax = v[0].y_q4;
        for (int k = 1; k < 3; k++)
            ymin = v[k].y_q4 < ymin ? v[k].y_q4 : ymin, ymax = v[k].y_q4 > ymax ? v[k].y_q4 : ymax;
        const int32_t row = first_row(ymin) < 0 ? 0 : first_row(ymin);
        const int32_t last = last_row(ymax) > 239 ? 239 : last_row(ymax);
        if (row > last)
            continue;
        memset(mem, 0, sizeof mem);
        t->h.y_last = (int16_t)last;
        shade__tri_setup(&f, t, v, row);
        int outside = 0;
        for (int32_t y = row;; y++) {
            const int32_t first = t->left.p, end = t->right.p;
            if (first < end) {
                outside |= first < 0 || end > 320;
                if (t->h.plain)
                    assert_true(first >= 0 && end <= 320);
                rows += t->h.plain;
            }
            (void)pdda_step(&t->left);
            (void)pdda_step(&t->right);
            if (--t->event_rows != 0)
                continue;
            if (y == last)
                break;
            shade__tri_switch(&f, t, y + 1);
            t->event_rows = (int16_t)(last - y);
        }
        plain += t->h.plain, cut += outside;
        assert_true(!(t->h.plain && t->h.clamp));
    }
    print_message("plain triangles: %d, %d rows inside the frame; %d others cut at its sides\n", plain, rows, cut);
    assert_true(plain > 1000 && cut > 1000);
}

/* An object of one point (the eye-point and band tests set its transform themselves). */
static void one_point_object(shade_mesh *mesh, shade_object *ob, const shade_vec3 *pos)
{
    memset(mesh, 0, sizeof *mesh);
    mesh->positions = pos;
    mesh->vertex_count = 1;
    memset(ob, 0, sizeof *ob);
    ob->mesh = mesh;
}

/* A model point to eye space: each coordinate is round(sum / 2^16) + move, halves away from
 * zero, saturated to int32, with sum the row of the object's folded matrix times the point
 * (vertex.c does the rounding and the move in one add). Written out here in 64-bit integers,
 * for random matrices and points, and for sums that end in exactly a half of either sign. */
static void test_eye_point(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    shade_mesh mesh;
    shade_object ob;
    const shade_vec3 one_pos = {0, 0, 0};
    one_point_object(&mesh, &ob, &one_pos);
    s.camera.view = shade_transform_identity();
    int halves = 0, saturated = 0;
    for (int trial = 0; trial < 20000; trial++) {
        const int directed = trial % 4 == 0;
        ob.model = shade_transform_identity();
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                ob.model.rot.m[i][j] = directed ? (i == j) : rand_in(-(1 << 24), 1 << 24);
        ob.model.move.x = rand_in(INT32_MIN, INT32_MAX);
        ob.model.move.y = rand_in(-1000, 1000);
        ob.model.move.z = rand_in(INT32_MIN / 2, INT32_MAX / 2);
        objstate o;
        memset(&o, 0, sizeof o);
        shade__object_setup_one(&f, &ob, &o);
        const int32_t scale = 1 << rand_in(0, 22); /* points of every size */
        shade_vec3 p = {rand_in(INT32_MIN, INT32_MAX) / scale, rand_in(INT32_MIN, INT32_MAX) / scale,
                        rand_in(INT32_MIN, INT32_MAX) / scale};
        if (directed) /* an odd number of halves, of either sign */
            p.x = (2 * rand_in(-30000, 30000) + 1) * 32768, p.y = -(2 * rand_in(0, 30000) + 1) * 32768;
        int64_t e[3];
        shade__eye_point(&o, p, e);
        const int32_t pc[3] = {p.x, p.y, p.z};
        for (int i = 0; i < 3; i++) {
            int64_t sum = 0;
            for (int j = 0; j < 3; j++)
                sum += o.to_eye_q16[i][j] * pc[j];
            int64_t q = sum / 65536, r = sum % 65536; /* toward zero, then the half away from it */
            if (r >= 32768)
                q++;
            if (r <= -32768)
                q--;
            halves += r == 32768 || r == -32768;
            int64_t want = q + o.to_eye_q16[i][3];
            saturated += want > INT32_MAX || want < INT32_MIN;
            want = want > INT32_MAX ? INT32_MAX : want < INT32_MIN ? INT32_MIN : want;
            assert_int_equal(e[i], want);
        }
    }
    print_message("eye points: 60000 coordinates, %d of them exact halves, %d saturated\n", halves, saturated);
    assert_true(halves > 5000);
    assert_true(saturated > 1000);
}

/* A random rotation about the three axes in turn, as a caller's model makes one. */
static shade_mat3 random_rotation(void)
{
    const shade_mat3 a = shade_mat3_rotate(0, (uint32_t)rand_in(0, 65535)), b = shade_mat3_rotate(1, (uint32_t)rand_in(0, 65535)),
                     c = shade_mat3_rotate(2, (uint32_t)rand_in(0, 65535));
    const shade_mat3 ab = shade_mat3_mul(&a, &b);
    return shade_mat3_mul(&ab, &c);
}

/* Back faces found by their stored normals and offsets before any vertex is placed (frame.h,
 * shade__face_away, with vertex.c's face_cull_setup and shade_face_offsets). The oracle, in doubles from the object's
 * own folded transform: the triangle's eye-space vertices e_k = A p_k + t (A its q16 matrix
 * over 2^16, t its move) face the eye at the origin when (e1 - e0) x (e2 - e0) . (-e0) > 0.
 * No triangle that faces the eye, or is edge on to it, may be found away; every one seen
 * from behind by more than half a degree, from at least half the distance of the mesh's
 * origin, must be. Random rotations, scales and moves; q16
 * meshes and quantised ones; a third of the triangles built so that the eye lies almost in
 * their plane; two in five rotations a few units off in each element. A mirror, a mesh
 * without normals, or culling off finds nothing. */
static void test_face_away(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    s.camera.view = shade_transform_identity();
    long away = 0, clearly_back = 0, near_edge = 0, edge_kept = 0;
    for (int trial = 0; trial < 200000; trial++) {
        const int quantised = trial % 2;
        shade_object ob;
        memset(&ob, 0, sizeof ob);
        ob.model.rot = random_rotation();
        if (trial % 5 < 2) /* off a rotation by as much as is_rotation (vertex.c) lets pass */
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    ob.model.rot.m[i][j] += rand_in(-4, 4);
        ob.model.scale = rand_in(SHADE_ONE_Q16 / 8, 64 * SHADE_ONE_Q16);
        const int32_t reach = trial % 3 == 0 ? 1 << 22 : 1 << 28;
        ob.model.move = (shade_vec3){rand_in(-reach, reach), rand_in(-reach, reach), rand_in(-reach, reach)};
        shade_vec3 pos[3];
        shade_vec3_q15 q[3];
        const uint16_t idx[3] = {0, 1, 2};
        shade_mesh mesh;
        memset(&mesh, 0, sizeof mesh);
        mesh.indices = idx, mesh.vertex_count = 3, mesh.polygon_count = 1, mesh.poly_size = 3;
        const int32_t lim = quantised ? 32767 : 1 << 20;
        /* the eye in the mesh's units, roughly (where the near-edge ones aim) */
        double eye[3];
        {
            const int32_t(*r)[3] = ob.model.rot.m;
            for (int j = 0; j < 3; j++)
                eye[j] = -(r[0][j] * (double)ob.model.move.x + r[1][j] * (double)ob.model.move.y + r[2][j] * (double)ob.model.move.z) /
                         65536.0 / (ob.model.scale / 65536.0);
        }
        const int32_t ext_q16 = rand_in(SHADE_ONE_Q16 / 4, 256 * SHADE_ONE_Q16);
        if (quantised) /* q15 units: p_q16 = q ext / 2^15 */
            for (int j = 0; j < 3; j++)
                eye[j] *= 32768.0 / ext_q16;
        const int edge_on = trial % 3 == 1;
        int32_t pc[3][3];
        for (int k = 0; k < 2; k++)
            for (int j = 0; j < 3; j++)
                pc[k][j] = edge_on ? rand_in(-lim / 2, lim / 2) : rand_in(-lim, lim);
        double far = 1; /* the eye's reach from p0, for a step towards it that stays in the mesh */
        for (int j = 0; j < 3; j++)
            far = fmax(far, fabs(eye[j] - pc[0][j]));
        const double a = rand_in(-1000, 1000) / 4000.0, b = rand_in(1, 1000) / 4000.0 * lim / far; /* p2 within lim */
        for (int j = 0; j < 3; j++) {
            double v = rand_in(-lim, lim);
            if (edge_on) { /* p0 + a (p1 - p0) + b (eye - p0), a little off */
                v = pc[0][j] + a * (pc[1][j] - pc[0][j]) + b * (eye[j] - pc[0][j]) + rand_in(-2, 2);
            }
            v = v > lim ? lim : v < -lim ? -lim : v;
            pc[2][j] = (int32_t)v;
        }
        for (int k = 0; k < 3; k++) {
            pos[k] = (shade_vec3){pc[k][0], pc[k][1], pc[k][2]};
            q[k] = (shade_vec3_q15){(int16_t)pc[k][0], (int16_t)pc[k][1], (int16_t)pc[k][2]};
        }
        if (quantised)
            mesh.positions_q15 = q, mesh.extent_q16 = ext_q16;
        else
            mesh.positions = pos;
        shade_vec3_q14 n;
        int32_t off;
        shade_face_normals(&mesh, &n);
        shade_face_offsets(&mesh, &n, &off);
        mesh.face_normals = &n, mesh.face_offsets = &off;
        ob.mesh = &mesh;
        objstate o;
        memset(&o, 0, sizeof o);
        shade__object_setup_one(&f, &ob, &o);
        if (!o.face_cull)
            continue;
        double e[3][3];
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++)
                e[k][i] = ((double)o.to_eye_q16[i][0] * pc[k][0] + (double)o.to_eye_q16[i][1] * pc[k][1] +
                           (double)o.to_eye_q16[i][2] * pc[k][2]) / 65536.0 + (double)o.to_eye_q16[i][3];
        const double u[3] = {e[1][0] - e[0][0], e[1][1] - e[0][1], e[1][2] - e[0][2]};
        const double w[3] = {e[2][0] - e[0][0], e[2][1] - e[0][1], e[2][2] - e[0][2]};
        const double c[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        const double cl = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), el = sqrt(e[0][0] * e[0][0] + e[0][1] * e[0][1] + e[0][2] * e[0][2]);
        if (cl == 0 || el == 0)
            continue;
        const double facing = -(c[0] * e[0][0] + c[1] * e[0][1] + c[2] * e[0][2]) / (cl * el); /* the sine of the eye's angle to the plane */
        const int found = shade__face_away(&o, &mesh, 0);
        if (found && facing > -1e-12)
            fail_msg("trial %d: a triangle facing the eye (%.3g) found away", trial, facing);
        away += found;
        const double tl = sqrt((double)o.to_eye_q16[0][3] * (double)o.to_eye_q16[0][3] + (double)o.to_eye_q16[1][3] * (double)o.to_eye_q16[1][3] +
                               (double)o.to_eye_q16[2][3] * (double)o.to_eye_q16[2][3]);
        if (facing < -0.01 && el >= tl / 2) { /* its slack is a share of the eye's distance from the mesh's origin */
            clearly_back++;
            if (!found)
                fail_msg("trial %d: a back face (%.3g) not found", trial, facing);
        }
        if (fabs(facing) < 1e-4) {
            near_edge++;
            edge_kept += !found;
        }
    }
    print_message("face_away: %ld found away, %ld clearly back all found, %ld within 1e-4 of edge on (%ld left to the screen)\n",
                  away, clearly_back, near_edge, edge_kept);
    assert_true(clearly_back > 50000 && near_edge > 1000);
    /* what turns it off */
    shade_vec3 pos[3] = {{0, 0, 0}, {SHADE_ONE_Q16, 0, 0}, {0, SHADE_ONE_Q16, 0}};
    const uint16_t idx[3] = {0, 1, 2};
    shade_mesh mesh = {.positions = pos, .indices = idx, .vertex_count = 3, .polygon_count = 1, .poly_size = 3};
    shade_vec3_q14 n;
    int32_t off;
    shade_face_normals(&mesh, &n);
    shade_face_offsets(&mesh, &n, &off);
    shade_object ob = {.mesh = &mesh, .model = shade_transform_identity()};
    ob.model.move.z = -4 * SHADE_ONE_Q16;
    objstate o;
    shade__object_setup_one(&f, &ob, &o);
    assert_false(o.face_cull); /* no stored normals */
    mesh.face_normals = &n;
    shade__object_setup_one(&f, &ob, &o);
    assert_false(o.face_cull); /* nor offsets */
    mesh.face_offsets = &off;
    shade__object_setup_one(&f, &ob, &o);
    assert_true(o.face_cull);
    ob.model.rot.m[0][0] = -SHADE_ONE_Q16; /* a mirror */
    shade__object_setup_one(&f, &ob, &o);
    assert_false(o.face_cull);
    ob.model.rot.m[0][0] = SHADE_ONE_Q16;
    s.flags |= SHADE_NO_CULL;
    shade__object_setup_one(&f, &ob, &o);
    assert_false(o.face_cull);
    s.flags &= ~SHADE_NO_CULL;
}

/* A vertex's place in the cache (shade__vertex_place): outside the cache band, the band's sides
 * it lies past, and behind the near plane that too, by the band written out here. At depth d
 * (q16 eye units) the band's half-widths are floor(d kx / 2^16) and floor(d ky / 2^16) for the
 * frame's kx = tan_x (2 GUARD_Q4 / 16) / W and ky alike; a point lies past the left side when
 * x < -gx, past the right when x > gx, below when y < -gy, above when y > gy. The points
 * come at and one unit either side of every side, at every depth, and behind the near plane
 * (where d and so the half-widths are negative). */
static void test_vertex_band(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    f.guard_kx_q16 = (int64_t)s.camera.tan_half_x * (2 * GUARD_Q4 / 16) / f.w;
    f.guard_ky_q16 = (int64_t)s.camera.tan_half_y * (2 * GUARD_Q4 / 16) / f.h;
    s.camera.view = shade_transform_identity();
    shade_mesh mesh;
    shade_object ob;
    const shade_vec3 one_pos = {0, 0, 0};
    one_point_object(&mesh, &ob, &one_pos);
    ob.model = shade_transform_identity(); /* eye point = model point, exactly */
    objstate o;
    memset(&o, 0, sizeof o);
    shade__object_setup_one(&f, &ob, &o);
    int inside = 0, outside = 0, behind = 0, on_side = 0;
    for (int trial = 0; trial < 200000; trial++) {
        const int64_t d = trial % 8 == 0 ? rand_in(-(1 << 20), s.camera.near - 1) /* behind */
                                         : rand_in(s.camera.near, trial % 3 ? 1 << 22 : INT32_MAX / 2);
        const int64_t gx = (d * f.guard_kx_q16) >> 16, gy = (d * f.guard_ky_q16) >> 16; /* floors */
        int64_t x = rand_in(-1, 1) * gx + rand_in(-1, 1), y = rand_in(-1, 1) * gy + rand_in(-1, 1);
        if (trial % 5 == 0) { /* anywhere about the band */
            const int64_t bx = 2 * llabs(gx) + 2, by = 2 * llabs(gy) + 2;
            const int32_t lx = bx > INT32_MAX ? INT32_MAX : (int32_t)bx, ly = by > INT32_MAX ? INT32_MAX : (int32_t)by;
            x = rand_in(-lx, lx), y = rand_in(-ly, ly);
        }
        if (x < INT32_MIN || x > INT32_MAX || y < INT32_MIN || y > INT32_MAX)
            continue;
        uint8_t want = (uint8_t)((d < s.camera.near ? CLIP_NEAR : 0) | (x < -gx ? CLIP_LEFT : 0) | (x > gx ? CLIP_RIGHT : 0) |
                                 (y < -gy ? CLIP_BOTTOM : 0) | (y > gy ? CLIP_TOP : 0));
        on_side += x == gx || x == -gx || y == gy || y == -gy;
        const shade_vec3 p = {(int32_t)x, (int32_t)y, (int32_t)-d};
        vcache c;
        shade__vertex_place(&f, &o, p, &c);
        if (want == 0) {
            assert_int_not_equal(c.x, VC_CLIPPED);
            inside++;
        } else {
            assert_int_equal(c.x, VC_CLIPPED);
            assert_int_equal(c.y, want);
            outside++;
            behind += (want & CLIP_NEAR) != 0;
        }
    }
    print_message("vertex band: %d inside, %d outside (%d behind the near plane), %d on a side\n", inside, outside,
                  behind, on_side);
    assert_true(inside > 20000 && outside > 20000 && behind > 10000 && on_side > 20000);
}

/* A monotone n-gon's rows take the first two edges of its list on trust (span.c): every row
 * of one crosses exactly two of its edges, and the list, in the order of the edges' first rows
 * with the finished ones dropped as the row drops them, starts with those two. Random polygons
 * (near-convex, twisted quads, many flat edges, random), reaching past every side of the
 * frame, are set up here, and each row of every one set-up calls monotone is checked against
 * the crossings counted from its vertices: row r crosses edge a-b when r's centre 16 r + 8
 * lies in [min y, max y) of the edge. */
static void test_ngon_monotone_rows(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    _Alignas(8) static uint8_t mem[1 << 16];
    f.pool = mem;
    f.rec_stride = shade__rec_stride(SHADE_GOURAUD);
    const uint32_t recs = 1 + SHADE_MAX_POLY_VERTS;
    assert_true(f.rec_stride * recs <= sizeof mem);
    int monotone = 0, other = 0, rows = 0;
    for (int trial = 0; trial < 6000; trial++) {
        const int kind = trial % 4;
        const unsigned n = kind == 1 ? 4 : 4 + (unsigned)rand_in(0, 4);
        pvert v[8];
        const double cx = rand_in(-100, 420), cy = rand_in(-100, 340), rx = rand_in(2, 300), ry = rand_in(2, 300);
        for (unsigned k = 0; k < n; k++) {
            /* kind 1 goes round its four points in the order 0 2 1 3: a twisted quad */
            const unsigned at = kind == 1 ? (k == 1 ? 2 : k == 2 ? 1 : k) : k;
            const double t = 2 * M_PI * (at + 0.4 * rand_in(-1, 1)) / n;
            v[k].x_q4 = (int32_t)lround(16 * (cx + rx * cos(t)));
            v[k].y_q4 = (int32_t)lround(16 * (cy + ry * sin(t)));
            if (kind == 2) /* three heights only: flat edges */
                v[k].y_q4 = (int32_t)(16 * cy) + 16 * (int32_t)ry * rand_in(-1, 1);
            if (kind == 3)
                v[k].x_q4 = rand_in(-16 * 100, 16 * 420), v[k].y_q4 = rand_in(-16 * 100, 16 * 340);
            v[k].z = (uint32_t)rand_in(DEPTH_MIN, DEPTH_MAX) << 16;
            for (int a = 0; a < 3; a++)
                v[k].a[a] = rand_in(0, INTENSITY_MAX);
        }
        int32_t ymin = v[0].y_q4, ymax = v[0].y_q4;
        for (unsigned k = 1; k < n; k++)
            ymin = v[k].y_q4 < ymin ? v[k].y_q4 : ymin, ymax = v[k].y_q4 > ymax ? v[k].y_q4 : ymax;
        const int32_t row = first_row(ymin) < 0 ? 0 : first_row(ymin);
        if (row > last_row(ymax) || row > f.h - 1)
            continue;
        shade__pool_init(&f, recs);
        ngon_rec *g = rec_at(&f, f.free_rec);
        f.free_rec = g->h.next;
        shade__ngon_setup(&f, g, v, n, row);
        if (!g->monotone) {
            other++;
            continue;
        }
        monotone++;
        for (int32_t y = row; y <= g->h.y_last; y++, rows++) {
            unsigned crossings = 0;
            for (unsigned k = 0; k < n; k++) {
                const int32_t ya = v[k].y_q4, yb = v[(k + 1) % n].y_q4, c = 16 * y + 8;
                crossings += (ya < yb ? ya : yb) <= c && c < (ya < yb ? yb : ya);
            }
            assert_int_equal(crossings, 2);
            assert_int_not_equal(g->edges, NIL);
            const nedge_rec *a = rec_at(&f, g->edges);
            assert_int_not_equal(a->h.next, NIL);
            const nedge_rec *b = rec_at(&f, a->h.next);
            assert_true(a->y_first <= y && y <= a->h.y_last);
            assert_true(b->y_first <= y && y <= b->h.y_last);
            uint16_t *link = &g->edges; /* the finished ones out, among the first two */
            for (unsigned k = 0; k < 2 && *link != NIL; k++) {
                nedge_rec *e = rec_at(&f, *link);
                if (e->h.y_last == y)
                    *link = e->h.next;
                else
                    link = &e->h.next;
            }
        }
        assert_int_equal(g->edges, NIL); /* every edge left by the last row */
    }
    print_message("n-gon rows: %d monotone n-gons (%d rows), %d others\n", monotone, rows, other);
    assert_true(monotone > 2000);
    assert_true(other > 500);
}

/* The exact left crossing of triangle v on row y's centre as n / d (d > 0), and that edge's
 * slope as sn / d (q4 x per q4 y), written out from the vertices: of the edges that cross the
 * centre (top at or above it, bottom below), the one further left, or where they meet there,
 * the one going left faster below. */
typedef struct { int64_t n, d, sn; } left_cross;

static left_cross left_crossing(const pvert v[3], int32_t y)
{
    const int64_t yc = 16 * (int64_t)y + 8;
    left_cross best = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        const pvert *a = &v[k], *b = &v[(k + 1) % 3];
        const pvert *top = a->y_q4 < b->y_q4 ? a : b, *bot = a->y_q4 < b->y_q4 ? b : a;
        if (!(top->y_q4 <= yc && yc < bot->y_q4))
            continue;
        const int64_t d = bot->y_q4 - top->y_q4, dx = bot->x_q4 - top->x_q4;
        const left_cross c = {top->x_q4 * d + dx * (yc - top->y_q4), d, dx};
        if (best.d == 0 || c.n * best.d < best.n * c.d || (c.n * best.d == best.n * c.d && c.sn * best.d < best.sn * c.d))
            best = c;
    }
    return best;
}

/* Whether crossing a lies strictly left of b: by x, then by slope. */
static int cross_less(left_cross a, left_cross b)
{
    if (a.n * b.d != b.n * a.d)
        return a.n * b.d < b.n * a.d;
    return a.sn * b.d < b.sn * a.d;
}

/* A row's new triangles (shade__queue_tri, in random order) merged into the list of those
 * already there (shade__merge_row) leave one list in the order of the triangles' left
 * crossings on the row, every triangle in it once: what lets a closed mesh's spans skip the
 * depth test (active.c). Crossings come close together and often meet (fans around shared
 * vertices, some of them on the row's centre), so that the exact comparison and its slope
 * tie-break decide. The order is checked against the crossings written out above. */
static void test_row_merge(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    _Alignas(8) static uint8_t mem[1 << 16];
    enum { MAXT = 48 };
    f.pool = mem;
    f.rec_stride = shade__rec_stride(SHADE_GOURAUD);
    assert_true(f.rec_stride * MAXT <= sizeof mem);
    const int32_t row = 60, yc = 16 * row + 8;
    long pairs = 0, ties = 0, merged = 0;
    for (int trial = 0; trial < 2000; trial++) {
        pvert v[MAXT][3];
        left_cross lc[MAXT];
        int32_t shared[6][2]; /* fan centres: at the row's centre, or just above it */
        for (int k = 0; k < 6; k++)
            shared[k][0] = rand_in(16 * 100, 16 * 140), shared[k][1] = k < 3 ? yc : rand_in(yc - 15, yc);
        const int old = rand_in(0, MAXT / 2), count = old + rand_in(1, MAXT / 2);
        shade__pool_init(&f, MAXT);
        for (int t = 0; t < count; t++) {
            pvert *w = v[t];
            do {
                /* the first vertex on the row's first line (a new triangle) or above it (one
                 * already in the list), the others below the centre */
                if (t >= old && rand_in(0, 1)) {
                    const int k = rand_in(0, 5);
                    w[0].x_q4 = shared[k][0], w[0].y_q4 = shared[k][1];
                } else {
                    w[0].x_q4 = rand_in(16 * 100, 16 * 140);
                    w[0].y_q4 = t >= old ? rand_in(yc - 15, yc) : rand_in(yc - 16 * 30, yc);
                }
                for (int k = 1; k < 3; k++) {
                    w[k].x_q4 = w[0].x_q4 + rand_in(-16 * 30, 16 * 30);
                    w[k].y_q4 = yc + rand_in(1, 16 * 30);
                }
                if (rand_in(0, 3) == 0) /* a middle vertex above the row: its lower edge crosses */
                    w[1].y_q4 = rand_in(w[0].y_q4, yc);
            } while ((int64_t)(w[1].x_q4 - w[0].x_q4) * (w[2].y_q4 - w[0].y_q4) -
                         (int64_t)(w[2].x_q4 - w[0].x_q4) * (w[1].y_q4 - w[0].y_q4) == 0);
            for (int k = 0; k < 3; k++) {
                w[k].z = (uint32_t)rand_in(DEPTH_MIN, DEPTH_MAX) << 16;
                for (int a = 0; a < 3; a++)
                    w[k].a[a] = rand_in(0, INTENSITY_MAX);
            }
            lc[t] = left_crossing(w, row);
            assert_true(lc[t].d > 0);
            tri_rec *r = rec_at(&f, (uint16_t)t);
            shade__tri_setup(&f, r, w, row);
            r->h.kind = REC_TRI;
        }
        /* the list already there, in order; then the new ones queued in random order */
        uint16_t order[MAXT];
        for (int t = 0; t < old; t++) {
            int k = t;
            while (k > 0 && cross_less(lc[t], lc[order[k - 1]]))
                order[k] = order[k - 1], k--;
            order[k] = (uint16_t)t;
        }
        f.free_rec = NIL, f.head_rec = NIL, f.head_new = NIL, f.last_insert = NIL;
        for (int k = old - 1; k >= 0; k--) {
            rec_head *h = rec_at(&f, order[k]);
            h->next = f.head_rec;
            f.head_rec = order[k];
        }
        for (int t = old; t < count; t++) /* a random permutation of the new ones */
            order[t] = (uint16_t)t;
        for (int t = count - 1; t > old; t--) {
            const int k = rand_in(old, t);
            const uint16_t x = order[t];
            order[t] = order[k], order[k] = x;
        }
        for (int t = old; t < count; t++)
            shade__queue_tri(&f, order[t]);
        shade__merge_row(&f);
        assert_int_equal(f.head_new, NIL);
        int seen[MAXT] = {0}, n = 0;
        uint16_t prev = NIL;
        for (uint16_t i = f.head_rec; i != NIL; i = ((rec_head *)rec_at(&f, i))->next) {
            assert_true(i < count && !seen[i] && n < count);
            seen[i] = 1, n++;
            if (prev != NIL) {
                assert_false(cross_less(lc[i], lc[prev])); /* never one left of the one before */
                pairs++;
                ties += lc[i].n * lc[prev].d == lc[prev].n * lc[i].d;
            }
            prev = i;
        }
        assert_int_equal(n, count);
        merged += count - old;
    }
    print_message("row merge: %ld triangles merged, %ld neighbours in order (%ld meeting on the row)\n", merged, pairs, ties);
    assert_true(ties > 1000);
}

/* Clipping in eye space: the near plane, then the guard band. */
static void test_clipper(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    const int64_t near = s.camera.near, q = SHADE_ONE_Q16;
    pvert out[CLIP_VERTS];
    /* a triangle with one corner behind the near plane: a quadrilateral, every corner at or
     * in front of the plane, the cut's intensity the linear blend along its edge */
    const int64_t eye[3][3] = {{-q, 0, -4 * q}, {q, 0, -4 * q}, {0, q / 2, 0}};
    const int32_t attrs[3][MAX_ATTRS] = {{0}, {INTENSITY_MAX}, {INTENSITY_MAX / 2}};
    unsigned n = shade__clip_polygon(&f, eye, attrs, 3, CLIP_NEAR, 3, out);
    assert_int_equal(n, 4);
    /* z = near / -z: the two cuts lie on the near plane (z = 1, kept just below it), the two
     * corners in front at -z = 4, so z = near / 4, each a whole z16 (in q16_16 with its low 16
     * bits 0, as the vertex cache's are: set-up's short products take that) */
    unsigned on_plane = 0, in_front = 0;
    const double z16_front = floor((double)near * 65536.0 / (4.0 * (double)q) + 0.5);
    for (unsigned k = 0; k < n; k++) {
        assert_int_equal(out[k].z & 0xFFFFu, 0);
        on_plane += out[k].z == (uint32_t)DEPTH_MAX << 16;
        in_front += fabs((double)(out[k].z >> 16) - z16_front) <= 1.0;
    }
    assert_int_equal(on_plane, 2);
    assert_int_equal(in_front, 2);
    /* the cut on edge 1 -> 2: t = (4q - near) / (4q), intensity MAX + t (MAX/2 - MAX) */
    const double t12 = (4.0 * (double)q - (double)near) / (4.0 * (double)q);
    const double want12 = INTENSITY_MAX + t12 * (INTENSITY_MAX / 2 - INTENSITY_MAX);
    int found = 0;
    for (unsigned k = 0; k < n; k++)
        found |= fabs(out[k].a[0] - want12) < 4;
    assert_true(found);
    /* corners at -z = 3 whose near / 3 has a fraction: rounded to the nearest whole z16 */
    const int64_t third[3][3] = {{-q, 0, -3 * q}, {q, 0, -3 * q}, {0, q / 2, 0}};
    n = shade__clip_polygon(&f, third, attrs, 3, CLIP_NEAR, 3, out);
    assert_int_equal(n, 4);
    in_front = 0;
    for (unsigned k = 0; k < n; k++) {
        assert_int_equal(out[k].z & 0xFFFFu, 0);
        in_front += fabs((double)(out[k].z >> 16) - floor((double)near * 65536.0 / (3.0 * (double)q) + 0.5)) <= 1.0;
    }
    assert_int_equal(in_front, 2);
    /* wholly behind the plane: nothing left */
    const int64_t behind[3][3] = {{-q, 0, q}, {q, 0, q}, {0, q, 2 * q}};
    assert_int_equal(shade__clip_polygon(&f, behind, attrs, 3, CLIP_NEAR, 3, out), 0);
    /* reaching far right of the screen: cut at the guard band, CLIP_PX from the centre */
    const int64_t wide[3][3] = {{-q, -q, -2 * q}, {1000 * q, 0, -2 * q}, {-q, q, -2 * q}};
    n = shade__clip_polygon(&f, wide, attrs, 3, CLIP_RIGHT, 3, out);
    assert_int_equal(n, 4);
    int32_t maxx = INT32_MIN;
    for (unsigned k = 0; k < n; k++)
        maxx = out[k].x_q4 > maxx ? out[k].x_q4 : maxx;
    const int32_t band = 16 * (f.w / 2 + CLIP_PX);
    assert_true(maxx <= band + 16 && maxx >= band - 16);
}

/* The tiny-triangle test (frame.h, tri_covers_any) against coverage written out here: on each
 * row whose centre line y = 16 j + 8 lies in [ymin, ymax), the triangle's two crossings xa <= xb
 * as exact fractions (from whichever two edges span the row), and the pixels i with
 * xa <= 16 i + 8 < xb. Random triangles of every shape within a few pixels, vertices on and
 * off pixel centres, both windings. */
static int covered_written_out(const pvert *p, int32_t c0, int32_t c1, int32_t r0, int32_t r1)
{
    for (int32_t j = r0; j <= r1; j++) {
        const int64_t yc = 16 * j + 8;
        /* crossings as num / den with den > 0, from every edge with ya <= yc < yb */
        int64_t num[3], den[3];
        int found = 0;
        for (int k = 0; k < 3; k++) {
            const pvert *a = &p[k], *b = &p[(k + 1) % 3];
            const pvert *t = a->y_q4 < b->y_q4 ? a : b, *u = a->y_q4 < b->y_q4 ? b : a;
            if (t->y_q4 == u->y_q4 || yc < t->y_q4 || yc >= u->y_q4)
                continue;
            num[found] = (int64_t)t->x_q4 * (u->y_q4 - t->y_q4) + (int64_t)(u->x_q4 - t->x_q4) * (yc - t->y_q4);
            den[found] = u->y_q4 - t->y_q4;
            found++;
        }
        if (found != 2)
            continue; /* the row misses the triangle (two crossings exactly when it meets it) */
        const int lo = num[0] * den[1] <= num[1] * den[0] ? 0 : 1; /* the left crossing */
        for (int32_t i = c0; i <= c1; i++) {
            const int64_t xc = 16 * i + 8;
            if (num[lo] <= xc * den[lo] && xc * den[1 - lo] < num[1 - lo])
                return 1;
        }
    }
    return 0;
}

static void test_tiny_cover(void **state)
{
    (void)state;
    unsigned covered = 0, empty = 0;
    for (int trial = 0; trial < 200000; trial++) {
        pvert p[3];
        const int32_t ox = 16 * rand_in(0, 8), oy = 16 * rand_in(0, 8), span = trial % 3 == 0 ? 16 : 40;
        for (int k = 0; k < 3; k++) { /* a third on the q4 grid of pixel centres and halves */
            p[k].x_q4 = ox + (trial % 5 == 0 ? 8 * rand_in(0, span / 8) : rand_in(0, span));
            p[k].y_q4 = oy + (trial % 5 == 0 ? 8 * rand_in(0, span / 8) : rand_in(0, span));
        }
        const int64_t area2 = (int64_t)(p[1].x_q4 - p[0].x_q4) * (p[2].y_q4 - p[0].y_q4) -
                              (int64_t)(p[2].x_q4 - p[0].x_q4) * (p[1].y_q4 - p[0].y_q4);
        if (area2 == 0)
            continue; /* skipped before it gets here */
        int32_t minx = p[0].x_q4, maxx = minx, miny = p[0].y_q4, maxy = miny;
        for (int k = 1; k < 3; k++) {
            minx = p[k].x_q4 < minx ? p[k].x_q4 : minx, maxx = p[k].x_q4 > maxx ? p[k].x_q4 : maxx;
            miny = p[k].y_q4 < miny ? p[k].y_q4 : miny, maxy = p[k].y_q4 > maxy ? p[k].y_q4 : maxy;
        }
        const int32_t c0 = ceil16(minx - 8), c1 = ceil16(maxx - 8) - 1, r0 = first_row(miny), r1 = last_row(maxy);
        if (c0 > c1 || r0 > r1)
            continue;
        const int want = covered_written_out(p, c0, c1, r0, r1);
        /* the 32-bit and the 64-bit edges (frame.h, tri_covers_any_in) agree */
        assert_int_equal(tri_covers_any_in(p, c0, c1, r0, r1, 1), want);
        if (tri_covers_any(p, c0, c1, r0, r1) != want)
            fail_msg("(%d,%d) (%d,%d) (%d,%d): tiny test %d, written out %d", p[0].x_q4, p[0].y_q4, p[1].x_q4,
                     p[1].y_q4, p[2].x_q4, p[2].y_q4, !want, want);
        covered += (unsigned)want;
        empty += (unsigned)!want;
    }
    print_message("tiny triangles: %u cover a pixel centre, %u cover none\n", covered, empty);
    assert_true(covered > 1000 && empty > 1000);
}

/* Whether pixel (i, j) is covered, by the rule covered_written_out applies. */
static int pixel_written_out(const pvert *p, int32_t i, int32_t j)
{
    return covered_written_out(p, i, i, j, j);
}

/* A tiny triangle's record (frame.h, tiny_rec) against the coverage written out above and the
 * plane in doubles: the same pixels in row order, depth within a unit and 2^-16 of the
 * vertices' spread (the weights are q16), and each RGB565 field the plane's value rounded,
 * but for values within 2^-10 of a half. The polygon pass's classification of it (tri_rows),
 * and each row's pixels drawn straight away (shade__tiny_direct), as the record has them. */
static void test_tiny_setup(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    set_format(&f, SHADE_RGB565);
    _Alignas(8) uint8_t mem[256];
    tiny_rec *t = (tiny_rec *)(void *)mem;
    assert_true(sizeof(tiny_rec) <= shade__rec_stride(SHADE_GOURAUD) && sizeof(tiny_rec) <= shade__rec_stride(SHADE_FLAT));
    unsigned tiny = 0, pixels = 0, not_tiny = 0, direct = 0;
    for (int trial = 0; trial < 100000; trial++) {
        pvert p[3];
        const int32_t ox = 16 * rand_in(-2, 320), oy = 16 * rand_in(-2, 240), span = trial % 3 == 0 ? 16 : 48;
        for (int k = 0; k < 3; k++) {
            p[k].x_q4 = ox + (trial % 5 == 0 ? 8 * rand_in(0, span / 8) : rand_in(0, span));
            p[k].y_q4 = oy + (trial % 5 == 0 ? 8 * rand_in(0, span / 8) : rand_in(0, span));
            p[k].z = (uint32_t)rand_in(DEPTH_MIN, DEPTH_MAX) << 16;
            for (int c = 0; c < 3; c++)
                p[k].a[c] = rand_in(0, f.chan_max[c]);
        }
        const int64_t area2 = (int64_t)(p[1].x_q4 - p[0].x_q4) * (p[2].y_q4 - p[0].y_q4) -
                              (int64_t)(p[2].x_q4 - p[0].x_q4) * (p[1].y_q4 - p[0].y_q4);
        tri_box b;
        if (area2 == 0)
            continue;
        if (!shade__tiny_centres(&f, p, &b)) {
            not_tiny++;
            continue;
        }
        const int32_t c0 = b.c0, c1 = b.c1, r0 = b.r0, r1 = b.r1;
        assert_true(c0 >= 0 && c1 < 320 && r0 >= 0 && r1 < 240 && (c1 - c0 + 1) * (r1 - r0 + 1) <= TINY_CENTRES);
        shade__tiny_setup(&f, t, p, &b);
        tiny++;
        unsigned k = 0;
        for (int32_t j = r0; j <= r1; j++)
            for (int32_t i = c0; i <= c1; i++) {
                if (!pixel_written_out(p, i, j))
                    continue;
                assert_true(k < t->n);
                assert_int_equal(t->x[k], i);
                assert_int_equal(t->top + t->dy[k], j);
                const double cx = 16.0 * i + 8, cy = 16.0 * j + 8;
                pvert pz[3];
                memcpy(pz, p, sizeof pz);
                for (int v = 0; v < 3; v++)
                    pz[v].a[0] = (int32_t)(p[v].z >> 8); /* the depth plane, in doubles, at 1/256 scale */
                const double z = plane_at(pz, 0, cx, cy) * 256;
                const double spread = fabs((double)p[1].z - p[0].z) + fabs((double)p[2].z - p[0].z);
                assert_true(fabs((double)t->z[k] - z) <= 257 + spread * 0x1p-16);
                const unsigned word = t->px[k][0] * 256u + t->px[k][1];
                const unsigned field[3] = {word >> 11, (word >> 5) & 63u, word & 31u};
                for (int c = 0; c < 3; c++) {
                    const double v = plane_at(p, c, cx, cy) / 65536.0, want = floor(v + 0.5);
                    if (fabs(v - floor(v) - 0.5) > 0x1p-10)
                        assert_int_equal(field[c], (unsigned)(want < 0 ? 0 : want));
                }
                k++, pixels++;
            }
        assert_int_equal(t->n, k);
        /* the polygon pass's word for it (frame.h, tri_rows): tiny, on one row of candidates or
         * more, and drawn on that row straight away (shade__tiny_direct) with the record's
         * pixels exactly */
        int32_t top, bottom, row = -1;
        const int32_t kind = tri_rows(&f, p[0].x_q4, p[0].y_q4, p[1].x_q4, p[1].y_q4, p[2].x_q4, p[2].y_q4, &top, &bottom, &row);
        assert_int_equal(kind, t->n == 0 ? 0 : r0 == r1 ? 3 : 2);
        if (kind == 3)
            assert_int_equal(row, r0);
        direct += kind == 3;
        for (int32_t j = r0; j <= r1; j++) {
            int16_t dx[TINY_CENTRES];
            uint32_t dz[TINY_CENTRES];
            uint8_t dpx[TINY_CENTRES][3];
            const unsigned n = shade__tiny_direct(&f, &t->h, p, c0, c1, j, dx, dz, dpx);
            unsigned m = 0;
            for (unsigned q = 0; q < t->n; q++) {
                if (t->top + t->dy[q] != j)
                    continue;
                assert_true(m < n);
                assert_int_equal(dx[m], t->x[q]);
                assert_int_equal(dz[m], t->z[q]);
                assert_memory_equal(dpx[m], t->px[q], 2);
                m++;
            }
            assert_int_equal(m, n);
        }
    }
    print_message("tiny set-up: %u tiny triangles (%u on one row, drawn straight away), %u pixels, %u not tiny\n", tiny,
                  direct, pixels, not_tiny);
    assert_true(tiny > 10000 && pixels > 10000 && not_tiny > 1000 && direct > 1000);
}

/* Gouraud's vertices lit in the mesh's own space (vertex.c, lights_to_object): each vertex's
 * colour, under random view and model rotations and one or two directional lights, against the
 * float reference's illumination at the eye-space unit normal R n / |R n| (R composed here in
 * doubles). Without a specular term the lights turn into the mesh's space, and the colours must
 * lie within 0.2 of an 8-bit step of the model (the cache keeps an eighth of one, a quarter for
 * blue); with one the normal turns into the eye's, as before, within a step (the exponent
 * magnifies the normal's rounding). */
static void test_vertex_light_object(void **state)
{
    (void)state;
    frame f;
    shade_scene s;
    make_frame(&f, &s, 320, 240, SHADE_GOURAUD);
    enum { NV = 64 };
    shade_vec3_q14 normals[NV];
    shade_vec3 positions[NV];
    uint16_t indices[3] = {0, 1, 2};
    uint32_t rgb[NV];
    shade_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions, mesh.normals = normals, mesh.indices = indices;
    mesh.vertex_count = NV, mesh.polygon_count = 1, mesh.poly_size = 3;
    memset(positions, 0, sizeof positions);
    shade_light lights[2];
    shade_object ob;
    memset(&ob, 0, sizeof ob);
    ob.mesh = &mesh;
    s.objects = &ob, s.object_count = 1, s.lights = lights;
    f.vc_rgb = rgb;
    double worst_obj = 0, worst_eye = 0;
    long checked = 0;
    for (int trial = 0; trial < 3000; trial++) {
        s.camera.view = shade_transform_identity();
        const shade_mat3 va = shade_mat3_rotate(0, (uint32_t)rand_in(0, 65535)), vb = shade_mat3_rotate(1, (uint32_t)rand_in(0, 65535));
        const shade_mat3 ma = shade_mat3_rotate(2, (uint32_t)rand_in(0, 65535)), mb = shade_mat3_rotate(0, (uint32_t)rand_in(0, 65535));
        s.camera.view.rot = shade_mat3_mul(&va, &vb);
        ob.model = shade_transform_identity();
        ob.model.rot = shade_mat3_mul(&ma, &mb);
        ob.model.move.z = -3 * SHADE_ONE_Q16;
        s.light_count = (uint8_t)(1 + trial % 2);
        for (int l = 0; l < s.light_count; l++) {
            lights[l].kind = SHADE_LIGHT_DIRECTIONAL;
            lights[l].vec = (shade_vec3){rand_in(-SHADE_ONE_Q16, SHADE_ONE_Q16), rand_in(-SHADE_ONE_Q16, SHADE_ONE_Q16),
                                         rand_in(SHADE_ONE_Q16 / 4, SHADE_ONE_Q16)};
            lights[l].colour = (shade_rgb){rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16)};
        }
        s.ambient = (shade_rgb){rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16)};
        ob.material.colour = (shade_rgb){rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16), rand_in(0, SHADE_ONE_Q16)};
        ob.material.ambient = rand_in(0, SHADE_ONE_Q16 / 4);
        ob.material.diffuse = rand_in(0, SHADE_ONE_Q16 / 2);
        ob.material.specular = trial % 3 ? rand_in(0, SHADE_ONE_Q16 / 2) : 0;
        ob.material.shininess = (uint16_t)rand_in(1, 64);
        for (int v = 0; v < NV; v++) { /* unit normals, rounded to q2_14 */
            double n[3], len;
            do {
                for (int k = 0; k < 3; k++)
                    n[k] = rand_in(-1000000, 1000000) / 1e6;
                len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            } while (len < 0.1 || len > 1);
            normals[v] = (shade_vec3_q14){(int16_t)lround(n[0] / len * 16384), (int16_t)lround(n[1] / len * 16384),
                                          (int16_t)lround(n[2] / len * 16384)};
        }
        objstate o;
        memset(&o, 0, sizeof o);
        shade__object_setup_one(&f, &ob, &o);
        assert_true(o.light_obj == (ob.material.specular == 0)); /* a specular term keeps the eye's */
        double r[3][3]; /* view rotation times model rotation, in doubles */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                r[i][j] = 0;
                for (int k = 0; k < 3; k++)
                    r[i][j] += s.camera.view.rot.m[i][k] / 65536.0 * (ob.model.rot.m[k][j] / 65536.0);
            }
        for (int v = 0; v < NV; v++) {
            rgb[v] = VC_UNLIT_RGB;
            shade__vertex_shade(&f, &o, &mesh, (uint32_t)v);
            const double nm[3] = {normals[v].x / 16384.0, normals[v].y / 16384.0, normals[v].z / 16384.0};
            double ne[3], len = 0;
            for (int i = 0; i < 3; i++)
                ne[i] = r[i][0] * nm[0] + r[i][1] * nm[1] + r[i][2] * nm[2], len += ne[i] * ne[i];
            for (int i = 0; i < 3; i++)
                ne[i] /= sqrt(len);
            /* not where N.L is all but 0 for a light with a specular term: the model's gate
             * there, N.L > 0, turns a whole highlight on or off (R.V need not be small) */
            int edge = 0;
            for (int l = 0; l < s.light_count; l++) {
                const double lw[3] = {lights[l].vec.x / 65536.0, lights[l].vec.y / 65536.0, lights[l].vec.z / 65536.0};
                double le[3], ll = 0;
                for (int i = 0; i < 3; i++) {
                    le[i] = 0;
                    for (int k = 0; k < 3; k++)
                        le[i] += s.camera.view.rot.m[i][k] / 65536.0 * lw[k];
                    ll += le[i] * le[i];
                }
                edge |= ob.material.specular != 0 && fabs(ne[0] * le[0] + ne[1] * le[1] + ne[2] * le[2]) < 0.002 * sqrt(ll);
            }
            if (edge)
                continue;
            const double p[3] = {0, 0, -3};
            double want[3];
            ref_illuminate(&s, 0, ne, p, want);
            const double got[3] = {(rgb[v] & 0x7FFu) / 8.0, (rgb[v] >> 11 & 0x7FFu) / 8.0, (rgb[v] >> 22) / 4.0};
            for (int c = 0; c < 3; c++) {
                const double e = fabs(got[c] - want[c]);
                double *const w = o.light_obj ? &worst_obj : &worst_eye;
                *w = e > *w ? e : *w;
                if (e > (o.light_obj ? 0.2 : 1.0))
                    fail_msg("trial %d vertex %d channel %d: %.3f against %.3f", trial, v, c, got[c], want[c]);
            }
            checked++;
        }
    }
    print_message("vertex light: %ld vertices, worst %.3f of an 8-bit step in the mesh's space, %.3f in the eye's\n",
                  checked, worst_obj, worst_eye);
}

/* phong_fast (illum.h) at normals of any length up to 1, as interpolation makes them where
 * vertex normals far apart meet: N.L from the normal's own direction, against doubles, within
 * the reciprocal root's 2^-14 (and the floors), for the largest diffuse coefficient too. A
 * normal a few units in the last place long once had its squared length read as a quarter
 * (its low bits dropped), came out 6 % bright, and overflowed the product at that coefficient. */
static void test_phong_fast_short_normals(void **state)
{
    (void)state;
    uint64_t seed = 0x5DEECE66Du;
    fast_lights fl;
    memset(&fl, 0, sizeof fl);
    fl.count = 1;
    fl.shininess = 1;
    const int32_t coef[3] = {131071, 65280, 1000}; /* the largest (light.c), full scale, small */
    double worst = 0;
    for (int trial = 0; trial < 200000; trial++) {
        /* a direction, a length of 2^-15 to 1 (q1_15: 1 unit to 2^15), log-uniform */
        double d[3], len = 0;
        for (int c = 0; c < 3; c++) {
            d[c] = (double)(tu_rand64(&seed) % 20001) / 10000 - 1;
            len += d[c] * d[c];
        }
        len = sqrt(len);
        if (len < 1e-3)
            continue;
        const double size = pow(2.0, (double)(tu_rand64(&seed) % 15001) / 1000);
        int32_t n[3];
        for (int c = 0; c < 3; c++)
            n[c] = (int32_t)floor(d[c] / len * size + 0.5);
        if (n[0] == 0 && n[1] == 0 && n[2] == 0)
            continue;
        /* the light along the normal's own direction, or near it */
        const double nl = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        double l[3], ll = 0;
        for (int c = 0; c < 3; c++) {
            l[c] = n[c] / nl + (trial & 1 ? (double)(tu_rand64(&seed) % 2001) / 10000 - 0.1 : 0);
            ll += l[c] * l[c];
        }
        for (int c = 0; c < 3; c++) {
            fl.dir[0][c] = (int32_t)floor(l[c] / sqrt(ll) * 32768 + 0.5);
            fl.diffuse[0][c] = coef[c];
        }
        uint32_t rgb[3];
        phong_fast(&fl, fl.dir, 1, 0, n[0], n[1], n[2], n[2], rgb);
        const double ndotl = ((double)n[0] * fl.dir[0][0] + (double)n[1] * fl.dir[0][1] + (double)n[2] * fl.dir[0][2]) / (nl * 32768);
        for (int c = 0; c < 3; c++) {
            double want = ndotl > 0 ? coef[c] * 256.0 * ndotl : 0;
            want = (want > 255.0 * 65536 ? 255.0 * 65536 : want) + 32768;
            const double err = fabs((double)rgb[c] - want);
            const double tol = coef[c] * 256.0 / 8192 + 512; /* 2^-13 of the term, and the floors */
            if (err > tol)
                fail_msg("n (%d, %d, %d), L (%d, %d, %d), coefficient %d: %u, want %.0f", n[0], n[1], n[2],
                         fl.dir[0][0], fl.dir[0][1], fl.dir[0][2], coef[c], rgb[c], want);
            worst = err / (coef[c] * 256.0) > worst ? err / (coef[c] * 256.0) : worst;
        }
    }
    print_message("phong_fast at normals 2^-15 to 1 long: worst error %.2g of the diffuse term\n", worst);
}

/* pow_q15 (illum.h) is the plain repeated squaring from the lowest bit, written out here with
 * its product starting at 1 and a squaring after every bit, for every x in q1_15 and shininess
 * 0 to 64 and the largest, 1024: starting the product at the lowest power and stopping at the
 * top bit change nothing. */
static void test_pow_plain(void **state)
{
    (void)state;
    for (uint32_t n = 0; n <= 1024; n = n < 64 ? n + 1 : 1024 + (n == 1024))
        for (uint32_t x = 0; x <= 32768; x++) {
            uint32_t r = 32768, p = x;
            for (uint32_t k = n; k != 0; k >>= 1) {
                if (k & 1u)
                    r = (r * p + 16384) >> 15;
                p = (p * p + 16384) >> 15;
            }
            if (pow_q15(x, n) != r)
                fail_msg("pow_q15(%u, %u) = %u, plain %u", x, n, pow_q15(x, n), r);
        }
}

/* The specular term's skip (illum.h): below pow_q15_zero_max(n) every power is 0, so skipping
 * them changes nothing; just above it one is not. Every x, for shininess 1 to 128 and 1024. */
static void test_pow_zero(void **state)
{
    (void)state;
    for (uint32_t n = 1; n <= 1024; n = n < 128 ? n + 1 : 1024 + (n == 1024)) {
        const uint32_t z = pow_q15_zero_max(n);
        for (uint32_t x = 0; x <= z; x++)
            assert_int_equal(pow_q15(x, n), 0);
        assert_true(pow_q15(z + 1, n) > 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dda_exact),
        cmocka_unit_test(test_phong_fast_short_normals),
        cmocka_unit_test(test_pow_plain),
        cmocka_unit_test(test_tiny_cover),
        cmocka_unit_test(test_tiny_setup),
        cmocka_unit_test(test_triangle_setup),
        cmocka_unit_test(test_triangle_plain),
#if TRI_RGB64
        cmocka_unit_test(test_triangle_setup_rgb64),
#endif
        cmocka_unit_test(test_pdda_by_step),
        cmocka_unit_test(test_vertex_light_object),
        cmocka_unit_test(test_clipper),
        cmocka_unit_test(test_eye_point),
        cmocka_unit_test(test_vertex_band),
        cmocka_unit_test(test_face_away),
        cmocka_unit_test(test_ngon_monotone_rows),
        cmocka_unit_test(test_row_merge),
        cmocka_unit_test(test_pow_zero),
    };
    return cmocka_run_group_tests_name("stages", tests, NULL, NULL);
}
