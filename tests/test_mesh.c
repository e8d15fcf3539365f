/* test_mesh.c - the textbook vertex normals (normalised sum of the unit normals of the faces
 * sharing the vertex) against the same formula in doubles, and mesh validation. */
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
#include "test_util.h"
#include "scanshade/mesh.h"
#include "scene.h"
#include "shapes.h"

/* The double-precision textbook normals: Newell face normals, unit, summed, normalised. */
static void textbook_normals(const shade_mesh *m, double (*out)[3])
{
    for (uint32_t v = 0; v < m->vertex_count; v++)
        out[v][0] = out[v][1] = out[v][2] = 0;
    for (uint32_t p = 0; p < m->polygon_count; p++) {
        const uint32_t f = shade_mesh_poly_first(m, p), n = shade_mesh_poly_count(m, p);
        double fn[3] = {0, 0, 0};
        for (uint32_t k = 0; k < n; k++) {
            const shade_vec3 a = m->positions[m->indices[f + k]], b = m->positions[m->indices[f + (k + 1) % n]];
            fn[0] += ((double)a.y - b.y) * ((double)a.z + b.z);
            fn[1] += ((double)a.z - b.z) * ((double)a.x + b.x);
            fn[2] += ((double)a.x - b.x) * ((double)a.y + b.y);
        }
        const double l = sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
        if (l == 0)
            continue;
        for (uint32_t k = 0; k < n; k++)
            for (int c = 0; c < 3; c++)
                out[m->indices[f + k]][c] += fn[c] / l;
    }
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const double l = sqrt(out[v][0] * out[v][0] + out[v][1] * out[v][1] + out[v][2] * out[v][2]);
        for (int c = 0; c < 3; c++)
            out[v][c] = l > 0 ? out[v][c] / l : 0;
    }
}

static double worst_error(const host_mesh *hm)
{
    double (*want)[3] = calloc(hm->mesh.vertex_count, sizeof *want);
    assert_non_null(want);
    textbook_normals(&hm->mesh, want);
    double worst = 0;
    for (uint32_t v = 0; v < hm->mesh.vertex_count; v++) {
        const shade_vec3_q14 n = hm->normals[v];
        worst = fmax(worst, fabs(n.x / 16384.0 - want[v][0]));
        worst = fmax(worst, fabs(n.y / 16384.0 - want[v][1]));
        worst = fmax(worst, fabs(n.z / 16384.0 - want[v][2]));
    }
    free(want);
    return worst;
}

static void make_mesh(host_mesh *hm, const double (*pos)[3], uint32_t nv, const uint16_t *idx,
                      uint32_t np, uint8_t size)
{
    memset(hm, 0, sizeof *hm);
    hm->positions = calloc(nv, sizeof *hm->positions);
    hm->normals = calloc(nv, sizeof *hm->normals);
    hm->indices = calloc((size_t)np * size, sizeof *hm->indices);
    hm->poly_start = NULL;
    for (uint32_t v = 0; v < nv; v++) {
        hm->positions[v].x = shapes_q16(pos[v][0]);
        hm->positions[v].y = shapes_q16(pos[v][1]);
        hm->positions[v].z = shapes_q16(pos[v][2]);
    }
    for (uint32_t i = 0; i < np * size; i++)
        hm->indices[i] = idx[i];
    hm->mesh = (shade_mesh){.positions = hm->positions, .normals = hm->normals, .indices = hm->indices,
                            .vertex_count = nv, .polygon_count = np, .poly_size = size};
    assert_int_equal(shade_mesh_check(&hm->mesh), 0);
    assert_true(shapes_compute_normals(hm));
}

static void test_three_faces_share_a_vertex(void **state)
{
    (void)state;
    /* An irregular corner: vertex 0 shared by three triangles of different sizes and slopes. */
    static const double pos[4][3] = {{0, 0, 0}, {2, 0.3, 0}, {0.2, 1.5, 0.1}, {0.1, 0.2, 3}};
    static const uint16_t idx[] = {0, 2, 1, 0, 1, 3, 0, 3, 2};
    host_mesh hm;
    make_mesh(&hm, pos, 4, idx, 3, 3);
    const double err = worst_error(&hm);
    print_message("3-face corner: worst component error %.2e\n", err);
    assert_true(err <= 2.0 / 16384);
    /* the sum uses unit face normals, not area-weighted ones: check the independent value */
    shade_vec3_q14 f[3];
    for (uint32_t p = 0; p < 3; p++)
        assert_int_equal(shade_face_normal(&hm.mesh, p, &f[p]), 0);
    shade_vec3_q14 want;
    shade_unit_q14((int64_t)f[0].x + f[1].x + f[2].x, (int64_t)f[0].y + f[1].y + f[2].y,
                   (int64_t)f[0].z + f[1].z + f[2].z, &want);
    assert_int_equal(hm.normals[0].x, want.x);
    assert_int_equal(hm.normals[0].y, want.y);
    assert_int_equal(hm.normals[0].z, want.z);
    shapes_free(&hm);
}

static void test_cube_corner(void **state)
{
    (void)state;
    host_mesh hm;
    assert_true(shapes_cube(&hm));
    const double err = worst_error(&hm);
    assert_true(err <= 2.0 / 16384);
    for (uint32_t v = 0; v < 8; v++) {
        const shade_vec3 p = hm.positions[v];
        const shade_vec3_q14 n = hm.normals[v];
        const double k = 1 / sqrt(3.0);
        assert_true(fabs(n.x / 16384.0 - (p.x > 0 ? k : -k)) <= 1.0 / 16384);
        assert_true(fabs(n.y / 16384.0 - (p.y > 0 ? k : -k)) <= 1.0 / 16384);
        assert_true(fabs(n.z / 16384.0 - (p.z > 0 ? k : -k)) <= 1.0 / 16384);
    }
    shapes_free(&hm);
}

static void test_sphere(void **state)
{
    (void)state;
    host_mesh hm;
    assert_true(shapes_sphere(&hm, 12, 24));
    const double err = worst_error(&hm);
    print_message("sphere: worst component error against the double formula %.2e\n", err);
    assert_true(err <= 2.0 / 16384);
    /* and on a closed sphere the textbook normal is close to the radius */
    double worst_angle = 0;
    for (uint32_t v = 0; v < hm.mesh.vertex_count; v++) {
        const shade_vec3 p = hm.positions[v];
        const shade_vec3_q14 n = hm.normals[v];
        const double l = sqrt((double)p.x * p.x + (double)p.y * p.y + (double)p.z * p.z);
        const double c = (n.x * (double)p.x + n.y * (double)p.y + n.z * (double)p.z) / (16384.0 * l);
        worst_angle = fmax(worst_angle, acos(fmin(1, c)));
    }
    print_message("sphere: worst angle between textbook normal and radius %.3f degrees\n",
                  worst_angle * 180 / M_PI);
    assert_true(worst_angle < 2.0 * M_PI / 180);
    shapes_free(&hm);
}

/* The unit face normal written out in doubles: Newell's sum over the polygon's edges. */
static void newell_unit(const shade_mesh *m, uint32_t p, double out[3])
{
    const uint32_t first = shade_mesh_poly_first(m, p), n = shade_mesh_poly_count(m, p);
    double s[3] = {0, 0, 0};
    for (uint32_t k = 0; k < n; k++) {
        const uint16_t ia = m->indices[first + k], ib = m->indices[first + (k + 1) % n];
        double a[3], b[3];
        if (m->positions) {
            a[0] = m->positions[ia].x, a[1] = m->positions[ia].y, a[2] = m->positions[ia].z;
            b[0] = m->positions[ib].x, b[1] = m->positions[ib].y, b[2] = m->positions[ib].z;
        } else {
            a[0] = m->positions_q15[ia].x, a[1] = m->positions_q15[ia].y, a[2] = m->positions_q15[ia].z;
            b[0] = m->positions_q15[ib].x, b[1] = m->positions_q15[ib].y, b[2] = m->positions_q15[ib].z;
        }
        s[0] += (a[1] - b[1]) * (a[2] + b[2]);
        s[1] += (a[2] - b[2]) * (a[0] + b[0]);
        s[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    const double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int c = 0; c < 3; c++)
        out[c] = len > 0 ? s[c] / len : 0;
}

/* shade_face_normals: unit, within a unit in the last place of the double formula, on
 * triangles and n-gons, q16 and quantised positions, and a zero vector for no area. */
static void test_face_normals(void **state)
{
    (void)state;
    host_mesh sphere, torus, cube;
    assert_true(shapes_sphere(&sphere, 12, 24));
    assert_true(shapes_torus(&torus, 1.0, 0.35, 16, 10));
    assert_true(shapes_cube(&cube));
    const shade_mesh *ms[3] = {&sphere.mesh, &torus.mesh, &cube.mesh};
    double worst = 0;
    uint32_t checked = 0;
    for (int k = 0; k < 3; k++) {
        const shade_mesh *m = ms[k];
        assert_non_null(m->face_normals); /* the shapes give their meshes them */
        shade_vec3_q14 *fn = calloc(m->polygon_count, sizeof *fn);
        assert_non_null(fn);
        shade_face_normals(m, fn);
        assert_memory_equal(fn, m->face_normals, m->polygon_count * sizeof *fn);
        for (uint32_t p = 0; p < m->polygon_count; p++) {
            double want[3];
            newell_unit(m, p, want);
            const double got[3] = {fn[p].x / 16384.0, fn[p].y / 16384.0, fn[p].z / 16384.0};
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(got[c] - want[c]));
            checked++;
        }
        free(fn);
    }
    print_message("face normals: %u polygons, worst component error %.2e (a unit in the last place %.2e)\n", checked,
                  worst, 1.0 / 16384);
    assert_true(worst <= 1.0 / 16384);
    /* quantised positions, and a polygon of no area (its three vertices in a line) */
    static const shade_vec3_q15 q[4] = {{0, 0, 0}, {20000, 3000, -100}, {-2000, 15000, 700}, {10000, 1500, -50}};
    static const uint16_t idx[6] = {0, 1, 2, 0, 3, 1};
    static const shade_vec3_q14 nrm[4] = {{0, 0, 16384}, {0, 0, 16384}, {0, 0, 16384}, {0, 0, 16384}};
    const shade_mesh qm = {.positions_q15 = q, .extent_q16 = 3 * SHADE_ONE_Q16, .normals = nrm, .indices = idx,
                           .vertex_count = 4, .polygon_count = 2, .poly_size = 3};
    assert_int_equal(shade_mesh_check(&qm), 0);
    shade_vec3_q14 fn[2];
    shade_face_normals(&qm, fn);
    double want[3];
    newell_unit(&qm, 0, want);
    assert_true(fabs(fn[0].x / 16384.0 - want[0]) <= 1.0 / 16384 && fabs(fn[0].y / 16384.0 - want[1]) <= 1.0 / 16384 &&
                fabs(fn[0].z / 16384.0 - want[2]) <= 1.0 / 16384);
    assert_int_equal(fn[1].x, 0), assert_int_equal(fn[1].y, 0), assert_int_equal(fn[1].z, 0);
    shapes_free(&sphere), shapes_free(&torus), shapes_free(&cube);
}

/* shade_face_offsets: ceil((2 |p0|_1 - n . p0) / 2^16) for each polygon, written out here in
 * exact integers, on the shapes and a quantised mesh; and what it is for (mesh.h): wherever
 * n . e + 2^16 offset + 2 |e|_1 < 0, the eye e lies behind the polygon's plane by the double
 * formula's unit normal, for eyes near and far. */
static void test_face_offsets(void **state)
{
    (void)state;
    host_mesh sphere, torus;
    assert_true(shapes_sphere(&sphere, 12, 24));
    assert_true(shapes_torus(&torus, 1.0, 0.35, 16, 10));
    static const shade_vec3_q15 q[3] = {{-30000, 1200, 500}, {20000, 3000, -100}, {-2000, 15000, 32767}};
    static const uint16_t qidx[3] = {0, 1, 2};
    static const shade_vec3_q14 nrm[3] = {{0, 0, 16384}, {0, 0, 16384}, {0, 0, 16384}};
    const shade_mesh qm = {.positions_q15 = q, .extent_q16 = 3 * SHADE_ONE_Q16, .normals = nrm, .indices = qidx,
                           .vertex_count = 3, .polygon_count = 1, .poly_size = 3};
    const shade_mesh *ms[3] = {&sphere.mesh, &torus.mesh, &qm};
    uint64_t rng = 12345;
    long behind = 0, tried = 0;
    for (int k = 0; k < 3; k++) {
        const shade_mesh *m = ms[k];
        shade_vec3_q14 *fn = calloc(m->polygon_count, sizeof *fn);
        int32_t *off = calloc(m->polygon_count, sizeof *off);
        assert_non_null(fn);
        assert_non_null(off);
        shade_face_normals(m, fn);
        shade_face_offsets(m, fn, off);
        if (k < 2) /* the shapes give their meshes them */
            assert_memory_equal(off, m->face_offsets, m->polygon_count * sizeof *off);
        for (uint32_t p = 0; p < m->polygon_count; p++) {
            const uint32_t first = shade_mesh_poly_first(m, p);
            const uint16_t v0 = m->indices[first];
            int64_t c[3];
            if (m->positions)
                c[0] = m->positions[v0].x, c[1] = m->positions[v0].y, c[2] = m->positions[v0].z;
            else
                c[0] = m->positions_q15[v0].x, c[1] = m->positions_q15[v0].y, c[2] = m->positions_q15[v0].z;
            const int64_t num = 2 * (llabs(c[0]) + llabs(c[1]) + llabs(c[2])) - (fn[p].x * c[0] + fn[p].y * c[1] + fn[p].z * c[2]);
            const int64_t want = num >= 0 ? (num + 65535) / 65536 : -(-num / 65536); /* the ceiling */
            assert_int_equal(off[p], want);
            double u[3];
            newell_unit(m, p, u);
            for (int t = 0; t < 200; t++) {
                const int64_t reach = t % 2 ? 1 << 18 : 1 << 24;
                int64_t e[3];
                for (int i = 0; i < 3; i++)
                    e[i] = (int64_t)(tu_rand64(&rng) % (uint64_t)(2 * reach + 1)) - reach;
                const int64_t d = fn[p].x * e[0] + fn[p].y * e[1] + fn[p].z * e[2] + 65536 * (int64_t)off[p] +
                                  2 * (llabs(e[0]) + llabs(e[1]) + llabs(e[2]));
                tried++;
                if (d >= 0)
                    continue;
                behind++;
                const double dist = u[0] * (double)(e[0] - c[0]) + u[1] * (double)(e[1] - c[1]) + u[2] * (double)(e[2] - c[2]);
                if (!(dist < 0))
                    fail_msg("mesh %d polygon %u: the eye (%lld %lld %lld) found behind, %g in front", k, p, (long long)e[0],
                             (long long)e[1], (long long)e[2], dist);
            }
        }
        free(fn);
        free(off);
    }
    print_message("face offsets: %ld of %ld eyes found behind a plane, each behind it by the double formula\n", behind, tried);
    assert_true(behind > tried / 4);
    shapes_free(&sphere), shapes_free(&torus);
}

static void test_mesh_check(void **state)
{
    (void)state;
    static const shade_vec3 pos[3] = {{0, 0, 0}, {65536, 0, 0}, {0, 65536, 0}};
    static const shade_vec3_q14 nrm[3] = {{0, 0, 16384}, {0, 0, 16384}, {0, 0, 16384}};
    uint16_t idx[6] = {0, 1, 2, 0, 1, 3};
    shade_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 3, .polygon_count = 1, .poly_size = 3};
    assert_int_equal(shade_mesh_check(&m), 0);
    m.polygon_count = 2; /* second triangle names vertex 3 */
    assert_int_equal(shade_mesh_check(&m), 2);
    /* one bad index at each place of a 7-triangle mesh, in the four-at-a-time part and the
     * tail alike: the polygon holding it is named */
    {
        uint16_t many[21];
        shade_mesh big = m;
        big.indices = many, big.polygon_count = 7;
        for (unsigned bad = 0; bad < 21; bad++) {
            for (unsigned k = 0; k < 21; k++)
                many[k] = (uint16_t)(k % 3);
            many[bad] = 3;
            assert_int_equal(shade_mesh_check(&big), bad / 3 + 1);
        }
    }
    /* the largest good index and the smallest bad one, for small and large vertex counts
     * (indices up to 65535: a 64-bit host checks four at once, each in a field of its own) */
    {
        static const uint32_t counts[6] = {1, 2, 255, 256, 32769, 65535};
        uint16_t many[21];
        shade_mesh big = m;
        big.indices = many, big.polygon_count = 7;
        for (unsigned c = 0; c < 6; c++) {
            big.vertex_count = counts[c];
            for (unsigned k = 0; k < 21; k++)
                many[k] = (uint16_t)(counts[c] - 1);
            assert_int_equal(shade_mesh_check(&big), 0);
            for (unsigned bad = 0; bad < 21; bad++) {
                many[bad] = (uint16_t)counts[c];
                assert_int_equal(shade_mesh_check(&big), bad / 3 + 1);
                many[bad] = (uint16_t)(counts[c] - 1);
            }
        }
    }
    m.polygon_count = 1;
    m.poly_size = 2;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX);
    m.poly_size = 3;
    m.normals = NULL;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX);
    m.normals = nrm;
    const uint32_t starts[2] = {0, 40}; /* a 40-gon is over SHADE_MAX_POLY_VERTS */
    m.poly_start = starts;
    assert_int_equal(shade_mesh_check(&m), 1);
    assert_int_equal(shade_mesh_check(NULL), UINT32_MAX);
    /* quantised: positions or positions_q15, not both, and an extent in (0, 256] */
    static const shade_vec3_q15 q15[3] = {{0, 0, 0}, {32767, 0, 0}, {0, 32767, 0}};
    m.poly_start = NULL;
    m.positions_q15 = q15;
    m.extent_q16 = SHADE_ONE_Q16;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX); /* both */
    m.positions = NULL;
    assert_int_equal(shade_mesh_check(&m), 0);
    m.extent_q16 = 0;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX);
    m.extent_q16 = 256 * SHADE_ONE_Q16 + 1;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX);
    m.positions_q15 = NULL, m.extent_q16 = SHADE_ONE_Q16;
    assert_int_equal(shade_mesh_check(&m), UINT32_MAX); /* neither */
}

/* A quantised mesh draws what its positions say. With the extent 2 (2^17 in q16), q1_15
 * coordinate q is the q16 position 4 q, so a sphere whose positions are multiples of 4 has an
 * exact quantised twin, and the two must give the same frame, bit for bit, in every mode: the
 * extent folded into the transform, Newell's face normals from the q15 points, clipping and
 * measuring all see the same geometry. A coarser extent gives nearly the same frame. */
static void test_quantised_positions(void **state)
{
    (void)state;
    host_mesh hm;
    assert_true(shapes_sphere(&hm, 16, 24));
    const uint32_t n = hm.mesh.vertex_count;
    shade_vec3_q15 *q = malloc(sizeof *q * n), *coarse = malloc(sizeof *coarse * n);
    assert_non_null(q);
    assert_non_null(coarse);
    for (uint32_t v = 0; v < n; v++) {
        shade_vec3 *p = &hm.positions[v];
        p->x &= ~3, p->y &= ~3, p->z &= ~3; /* multiples of 4 (the sphere's radius is 1) */
        q[v] = (shade_vec3_q15){(int16_t)(p->x / 4), (int16_t)(p->y / 4), (int16_t)(p->z / 4)};
        /* extent 1.5: q = round(p / 1.5 * 32768 / 65536), written out here, not mesh2c's code */
        coarse[v] = (shade_vec3_q15){(int16_t)lround(p->x / 3.0), (int16_t)lround(p->y / 3.0), (int16_t)lround(p->z / 3.0)};
    }
    hm.mesh.face_normals = NULL; /* the positions moved: each mesh finds its own, every frame */
    hm.mesh.face_offsets = NULL;
    shade_mesh qm = hm.mesh, cm = hm.mesh;
    qm.positions = NULL, qm.positions_q15 = q, qm.extent_q16 = 2 * SHADE_ONE_Q16;
    cm.positions = NULL, cm.positions_q15 = coarse, cm.extent_q16 = 3 * SHADE_ONE_Q16 / 2;
    assert_int_equal(shade_mesh_check(&qm), 0);
    for (int mode = 0; mode < 3; mode++)
        for (int near = 0; near < 2; near++) {
            host_scene hs;
            assert_true(scene_demo(&hs, (shade_shading)mode, 200, 150));
            hs.objects[0].model.move = (shade_vec3){0, 0, near ? 3 * SHADE_ONE_Q16 : 0}; /* near: through the near plane */
            hs.scene.object_count = 1;
            host_image a = {0}, b = {0}, c = {0};
            hs.objects[0].mesh = &hm.mesh;
            assert_int_equal(fu_render(&hs.scene, 200, 150, SHADE_RGB888, &a, NULL), SHADE_OK);
            hs.objects[0].mesh = &qm;
            size_t need = 0;
            const shade_target t = {200, 150, SHADE_RGB888, NULL};
            assert_int_equal(shade_measure(&hs.scene, &t, &need), SHADE_OK);
            assert_int_equal(fu_render(&hs.scene, 200, 150, SHADE_RGB888, &b, NULL), SHADE_OK);
            hs.objects[0].mesh = &cm;
            assert_int_equal(fu_render(&hs.scene, 200, 150, SHADE_RGB888, &c, NULL), SHADE_OK);
            uint32_t by_one = 0, by_more = 0, covered = 0;
            for (size_t i = 0; i < 200u * 150u; i++) {
                int worst = 0;
                for (size_t k = 0; k < 3; k++) {
                    const int d = abs(a.pixels[3 * i + k] - c.pixels[3 * i + k]);
                    worst = d > worst ? d : worst;
                }
                by_one += worst == 1;
                by_more += worst > 1;
                covered += memcmp(a.pixels + 3 * i, a.pixels, 3) != 0;
            }
            print_message("mode %d%s: exact twin identical: %s; extent 1.5: of ~%u pixels %u differ by 1, %u by more\n",
                          mode, near ? " (clipped)" : "", memcmp(a.pixels, b.pixels, 200u * 150u * 3u) ? "no" : "yes",
                          covered, by_one, by_more);
            assert_memory_equal(a.pixels, b.pixels, 200u * 150u * 3u);
            assert_true(by_more * 200 < covered); /* an edge moved past a pixel centre: under 0.5 % */
            image_free(&a), image_free(&b), image_free(&c);
            scene_free(&hs);
        }
    free(q);
    free(coarse);
    shapes_free(&hm);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_faces_share_a_vertex),
        cmocka_unit_test(test_cube_corner),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_face_normals),
        cmocka_unit_test(test_face_offsets),
        cmocka_unit_test(test_mesh_check),
        cmocka_unit_test(test_quantised_positions),
    };
    return cmocka_run_group_tests_name("mesh", tests, NULL, NULL);
}
