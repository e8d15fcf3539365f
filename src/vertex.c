/* vertex.c - the vertex pass: every vertex once a frame to eye space, projected to the screen,
 * and lit (Gouraud) or given its eye-space unit normal (Phong), into the vertex cache. */
#include "frame.h"
#include "illum.h"
#include "recip.h"

/* The vertex pass's per-vertex helpers, forced inline into it: GCC's inliner left them out
 * of line on a Cortex-M, where they cost a call a vertex (M3 sphere 50.4 -> 50.2), and on
 * the host once outcode took 32-bit eye points (the sphere's flat frame took 3 % more). */
#define PER_VERTEX static inline __attribute__((always_inline))

/* v as int32, saturated. On a Cortex-M one compare of its high word with its low word's
 * sign, where the general form compares both words twice; a host keeps the general form,
 * whose compare-and-move there took the sphere's flat frame 0.25 % fewer instructions. */
static inline int32_t sat32_words(int64_t v)
{
#if defined(__arm__)
    const int32_t lo = (int32_t)(uint32_t)(uint64_t)v, hi = (int32_t)shade_asr64(v, 32);
    if (hi != shade_asr(lo, 31))
        return hi < 0 ? INT32_MIN : INT32_MAX;
    return lo;
#else
    return shade_sat32(v);
#endif
}

/* round_shift(sum, 16) + move as one add and one shift: (sum + move 2^16 + 2^15 - (sum < 0))
 * >> 16 floors to the same value exactly (move 2^16 is a whole multiple of 2^16, and the
 * halves-away-from-zero rounding of a negative sum is the floor of sum + 2^15 - 1). The sums
 * stay under 2^58 (fold_transform), the bias under 2^48. The sign's -1 or 0 is the sum shifted
 * by 63 (an arithmetic shift, fixed.h): written - (sum < 0), GCC compared and subtracted (the
 * host's sphere +0.15 %). */
static inline int32_t eye_round(int64_t sum, int64_t bias)
{
    return sat32_words(shade_asr64(sum + bias + shade_asr64(sum, 63), 16));
}

/* Model point to eye space: e = (scale R) p + t with the scale folded into one q16_16 matrix
 * per frame. fold_transform() keeps its elements within +-256 (a rotation times the largest
 * scale), so each sum of products stays under 2^58; a quantised mesh's, up to 2^33 in q16,
 * take points below 2^15. Inline here, where the vertex pass takes it for every vertex;
 * shade__eye_point for the rest. The rows unrolled: GCC kept them a loop that stored e and
 * read it back (callgrind: the teapot's Gouraud frame -1.5 %, the sphere's -0.7 %; QEMU: the
 * micro:bit 151.7 -> 150.3 instructions a covered pixel, the an385 97.5 -> 97.2). */
static inline void eye_point(const objstate *o, shade_vec3 p, int32_t e[3])
{
#if defined(__arm__)
    if (o->eye32) { /* the same products from 32-bit elements: a Cortex-M's cheaper multiply (a
                       host's 64-bit one costs the same, and the branch would only add) */
        _Pragma("GCC unroll 3") for (int i = 0; i < 3; i++) {
            const int32_t *m = o->to_eye32[i];
            e[i] = eye_round(recip_smul_wide(m[0], p.x) + recip_smul_wide(m[1], p.y) + recip_smul_wide(m[2], p.z),
                             o->eye_bias[i]);
        }
        return;
    }
    _Pragma("GCC unroll 3") for (int i = 0; i < 3; i++) {
        const int64_t *m = o->to_eye_q16[i];
        e[i] = eye_round(recip_smul64(m[0], p.x) + recip_smul64(m[1], p.y) + recip_smul64(m[2], p.z), o->eye_bias[i]);
    }
#else
    int64_t v[3];
    _Pragma("GCC unroll 3") for (int i = 0; i < 3; i++) {
        const int64_t *m = o->to_eye_q16[i];
        const int64_t sum = recip_smul64(m[0], p.x) + recip_smul64(m[1], p.y) + recip_smul64(m[2], p.z);
        v[i] = shade_asr64(sum + o->eye_bias[i] + shade_asr64(sum, 63), 16);
    }
    /* the three in int32 range, as nearly always: one test for all (each v + 2^31 below 2^32),
     * where the saturation of each took two compares (teapot -0.7 %; test_eye_point holds both
     * paths, 13,791 of its coordinates saturated). A Cortex-M keeps the form above: there the
     * change moved GCC's inlining, an385 96.5 -> 97.1. */
    if (!((((uint64_t)v[0] + 0x80000000u) | ((uint64_t)v[1] + 0x80000000u) | ((uint64_t)v[2] + 0x80000000u)) >> 32)) {
        e[0] = (int32_t)v[0], e[1] = (int32_t)v[1], e[2] = (int32_t)v[2];
        return;
    }
    for (int i = 0; i < 3; i++)
        e[i] = sat32_words(v[i]);
#endif
}

void shade__eye_point(const objstate *o, shade_vec3 p, int64_t e[3])
{
    int32_t e32[3];
    eye_point(o, p, e32);
    e[0] = e32[0], e[1] = e32[1], e[2] = e32[2];
}

/* A quantised mesh's points are q1_15 fractions of its extent: p_q16 = q15 extent_q16 / 2^15,
 * so the extent goes into the matrix, M' = M extent_q16 / 2^15 (at most 2^9 M, 2^33). Its
 * points are below 2^15, so the products stay under 2^49 even then. extent_q16 0: none. */
static void fold_transform(objstate *o, const shade_transform *t, shade_q16 extent_q16)
{
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            int64_t v = shade_round_shift((int64_t)t->rot.m[i][j] * t->scale, 16);
            const int64_t lim = INT64_C(256) * SHADE_ONE_Q16;
            v = v > lim ? lim : v < -lim ? -lim : v;
            o->to_eye_q16[i][j] = extent_q16 ? shade_round_shift(v * extent_q16, 15) : v;
        }
        o->to_eye_q16[i][3] = i == 0 ? t->move.x : i == 1 ? t->move.y : t->move.z;
        o->eye_bias[i] = o->to_eye_q16[i][3] * 65536 + 32768;
    }
    o->eye32 = 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const int fits = o->to_eye_q16[i][j] >= INT32_MIN && o->to_eye_q16[i][j] <= INT32_MAX;
            o->eye32 &= (uint8_t)fits;
            o->to_eye32[i][j] = fits ? (int32_t)o->to_eye_q16[i][j] : 0; /* used only when eye32 */
        }
}

/* A rotation's rows are unit and at right angles to within 2^-12: q16_16 sines and cosines
 * are good to about 2^-15, and composing the view with a model turned about two axes loses a
 * few times that (the demo's torus: 2^-13.9). A unit normal turned by such a matrix is unit to
 * within 2^-12, under four steps of its q2_14 form and 1/16 of an 8-bit intensity step. */
static int is_rotation(const shade_mat3 *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++) {
            const int64_t d = (int64_t)r->m[i][0] * r->m[j][0] + (int64_t)r->m[i][1] * r->m[j][1] +
                              (int64_t)r->m[i][2] * r->m[j][2]; /* q32_32 */
            const int64_t want = i == j ? INT64_C(1) << 32 : 0;
            if (d - want > (INT64_C(1) << 20) || want - d > (INT64_C(1) << 20))
                return 0;
        }
    return 1;
}

/* The determinant of a q16_16 matrix, q48: negative for a mirror. */
static int64_t det_q48(const shade_mat3 *r)
{
    const int32_t(*a)[3] = r->m;
    return (int64_t)a[0][0] * ((int64_t)a[1][1] * a[2][2] - (int64_t)a[1][2] * a[2][1]) -
           (int64_t)a[0][1] * ((int64_t)a[1][0] * a[2][2] - (int64_t)a[1][2] * a[2][0]) +
           (int64_t)a[0][2] * ((int64_t)a[1][0] * a[2][1] - (int64_t)a[1][1] * a[2][0]);
}

/* The eye in the mesh's own units, for shade__face_away: p = -A^-1 t for the folded transform
 * e = A p + t (fold_transform), where A = s R, times extent / 2^15 for a quantised mesh. R is a
 * rotation to within 2^-12 (is_rotation), so R^T / s is A's inverse to within 2^-11 of itself;
 * A's rounding to q16 adds under 2^-12 when each row is 1/16 or more, and each division
 * truncates by under a unit. The slack takes 2^14 times 2^-9 of the eye's distance and 8
 * units for those, twice what they can add (tests/test_stages.c finds 1/64 of it too little),
 * and the normal's rounding against the eye, 2 |e|_1 (mesh.h). Not for a mirror (it turns the
 * screen's winding round), a scale the fold clamps or rounds coarsely, an eye 2^30 units or
 * more away in the mesh's units, nor a mesh without stored normals and offsets (or with
 * culling off): the screen's test then decides alone. */
static void face_cull_setup(const frame *f, const shade_mesh *m, const shade_transform *to_eye, objstate *o)
{
    o->face_cull = 0;
    o->eye_obj[0] = o->eye_obj[1] = o->eye_obj[2] = 0;
    o->away_slack = 0;
    if (!m->face_normals || !m->face_offsets || (f->s->flags & SHADE_NO_CULL) || !o->rigid ||
        det_q48(&o->normal_rot) <= 0 || to_eye->scale <= 0 || to_eye->scale > (1 << 23))
        return;
    for (int i = 0; i < 3; i++) {
        int64_t big = 0;
        for (int j = 0; j < 3; j++) {
            const int64_t a = o->to_eye_q16[i][j] < 0 ? -o->to_eye_q16[i][j] : o->to_eye_q16[i][j];
            big = a > big ? a : big;
        }
        if (big < SHADE_ONE_Q16 / 16)
            return;
    }
    const int32_t(*r)[3] = o->normal_rot.m;
    const int64_t lim = INT64_C(1) << 46, near = INT64_C(1) << 30;
    int64_t far = 0, sum = 0;
    int32_t eye[3];
    for (int j = 0; j < 3; j++) {
        /* q32: |R| <= 1 and |t| < 2^31 */
        const int64_t num = -(r[0][j] * o->to_eye_q16[0][3] + r[1][j] * o->to_eye_q16[1][3] + r[2][j] * o->to_eye_q16[2][3]);
        if (num >= lim || num <= -lim)
            return;
        const int64_t p = m->positions ? num / to_eye->scale : num * 32768 / ((int64_t)to_eye->scale * m->extent_q16);
        if (p >= near || p <= -near)
            return;
        eye[j] = (int32_t)p;
        far = p > far ? p : -p > far ? -p : far;
        sum += p < 0 ? -p : p;
    }
    o->eye_obj[0] = eye[0], o->eye_obj[1] = eye[1], o->eye_obj[2] = eye[2];
    o->away_slack = 64 * far + (INT64_C(1) << 17) + 2 * sum;
    o->face_cull = 1;
}

/* Gouraud's fast model under a rotation R (rigid): N.L = (R n).L = n.(R^T L), so the lights turn
 * into the mesh's own space once a frame and no vertex's normal need turn into the eye's
 * (shade__vertex_shade): callgrind, the sphere's Gouraud frame 1,297,978 -> 1,287,101
 * instructions, the 64x128 sphere's 8,560,261 -> 8,400,674. Each R^T L is made unit again, as
 * phong_fast makes the normal. Not with a specular term: R is a rotation only to within 2^-12,
 * n.(R^T L) / |R^T L| then differs from (R n).L / |R n| by as much, and the exponent magnifies
 * that in R.V to a step (tests/test_stages.c, test_vertex_light_object). */
static void lights_to_object(const frame *f, objstate *o)
{
    o->light_obj = f->s->shading == SHADE_GOURAUD && o->phong_fast && o->rigid && !o->fl_spec;
    if (!o->light_obj)
        return;
    const int32_t(*r)[3] = o->normal_rot.m; /* q16_16 */
    for (unsigned l = 0; l < o->fl.count; l++) {
        int32_t d[3];
        for (int j = 0; j < 3; j++) /* column j of R, times the q1_15 light: q1_15 */
            d[j] = (int32_t)shade_round_shift((int64_t)r[0][j] * o->fl.dir[l][0] + (int64_t)r[1][j] * o->fl.dir[l][1] +
                                                  (int64_t)r[2][j] * o->fl.dir[l][2],
                                              16);
        /* |d| within 2^-12 of 1: q2_30 below 2^31 */
        const uint32_t len2 = (uint32_t)(d[0] * d[0]) + (uint32_t)(d[1] * d[1]) + (uint32_t)(d[2] * d[2]);
        const int64_t k = rsqrt_near_unit_q16(len2); /* q16_16 */
        for (int j = 0; j < 3; j++)
            o->dir_obj[l][j] = (int32_t)shade_round_shift(d[j] * k, 16);
    }
}

void shade__object_setup_one(const frame *f, const shade_object *ob, objstate *o)
{
    const shade_scene *s = f->s;
    const shade_transform to_eye = shade_transform_compose(&s->camera.view, &ob->model);
    fold_transform(o, &to_eye, ob->mesh->positions ? 0 : ob->mesh->extent_q16);
    o->normal_rot = shade_mat3_mul(&s->camera.view.rot, &ob->model.rot);
    o->rigid = is_rotation(&o->normal_rot);
    face_cull_setup(f, ob->mesh, &to_eye, o);
    shade_lighting_setup(&o->light, &ob->material, s->ambient, s->lights, s->light_count,
                         &s->camera.view, (s->flags & SHADE_LOCAL_VIEWER) != 0);
    o->phong_fast = !o->light.has_point;
    o->pow_zero = pow_q15_zero_max(o->light.shininess);
    for (uint8_t l = 0; l < o->light.count; l++) {
        const shade_vec3 d = o->light.light[l].dir; /* unit, q16_16 */
        o->dir_q15[l][0] = shade_asr(d.x + 1, 1);
        o->dir_q15[l][1] = shade_asr(d.y + 1, 1);
        o->dir_q15[l][2] = shade_asr(d.z + 1, 1);
    }
    fast_lights_load(&o->fl, o);
    o->fl_spec = 0;
    for (unsigned l = 0; l < o->fl.count; l++)
        o->fl_spec |= o->fl.has_specular[l];
    lights_to_object(f, o);
    o->first_vertex = o->first_polygon = o->facing_word = 0;
}

void shade__object_setup(frame *f)
{
    uint32_t vbase = 0, pbase = 0, wbase = 0;
    for (uint8_t i = 0; i < f->s->object_count; i++) {
        const shade_object *ob = &f->s->objects[i];
        objstate *o = &f->obj[i];
        shade__object_setup_one(f, ob, o);
        o->first_vertex = vbase;
        o->first_polygon = pbase;
        o->facing_word = wbase;
        vbase += ob->mesh->vertex_count;
        pbase += ob->mesh->polygon_count;
        wbase += (ob->mesh->polygon_count + 31u) / 32u; /* a word of its own (work.c, facing_bytes) */
    }
}

/* Which sides of the cache band x and y lie outside, gx and gy its half-widths at the depth. */
static inline uint8_t band_bits(int32_t x, int32_t y, int64_t gx, int64_t gy)
{
    uint8_t c = 0;
    if (x < -gx) c |= CLIP_LEFT;
    if (x > gx) c |= CLIP_RIGHT;
    if (y < -gy) c |= CLIP_BOTTOM;
    if (y > gy) c |= CLIP_TOP;
    return c;
}

/* A point behind the near plane: its band bits from the signed depth (the clipper takes them). */
static __attribute__((noinline)) uint8_t outcode_near(const frame *f, const int32_t e[3], int64_t depth)
{
    /* the band's half-widths are at most 2^30 (render.c) */
    const int64_t gx = shade_asr64(recip_smul64(depth, (int32_t)f->guard_kx_q16), 16),
                  gy = shade_asr64(recip_smul64(depth, (int32_t)f->guard_ky_q16), 16);
    return CLIP_NEAR | band_bits(e[0], e[1], gx, gy);
}

PER_VERTEX uint8_t outcode(const frame *f, const int32_t e[3])
{
    const int64_t depth = -(int64_t)e[2];
    if (depth < f->s->camera.near)
        return outcode_near(f, e, depth);
    /* depth in [near, 2^31] and the half-widths in [0, 2^30]: one 32 x 32-bit product each */
    const uint32_t d = (uint32_t)depth;
    const int64_t gx = (int64_t)(recip_umul(d, (uint32_t)f->guard_kx_q16) >> 16),
                  gy = (int64_t)(recip_umul(d, (uint32_t)f->guard_ky_q16) >> 16);
    /* inside both ways, as nearly every vertex is: one unsigned compare an axis
     * (-g <= v <= g exactly when v + g, as unsigned, is at most 2 g; test_vertex_band). The
     * teapot's Gouraud frame -0.2 %, the micro:bit's 148.7 -> 148.2 instructions a pixel. */
    if ((uint64_t)(e[0] + gx) <= (uint64_t)(2 * gx) && (uint64_t)(e[1] + gy) <= (uint64_t)(2 * gy))
        return 0;
    return band_bits(e[0], e[1], gx, gy);
}

/* The cache's int16 clamp stands for this one too (vertex_place). */
_Static_assert(SCREEN_Q4_MAX > INT16_MAX, "screen clamp inside the cache's");

static int32_t clamp_screen(int64_t v)
{
    return v > SCREEN_Q4_MAX ? SCREEN_Q4_MAX : v < -SCREEN_Q4_MAX ? -SCREEN_Q4_MAX : (int32_t)v;
}

/* Perspective projection of an eye point (ex, ey, -depth) in front of the near plane and
 * inside the guard band, as offsets from the frame's centre: x = (x / -z) (W/2) / tan_x,
 * y = -(y / -z) (H/2) / tan_y in q28_4 rounded to nearest (not yet clamped), and z = near / -z
 * as q16_16 of z16. */
PER_VERTEX void project(const frame *f, int32_t ex, int32_t ey, uint32_t depth, int64_t *x_q4, int64_t *y_q4,
                        uint32_t *z)
{
    const shade_camera *c = &f->s->camera;
    /* The divisions are multiplications by reciprocals (recip.h: a Cortex-M has no 64-bit
     * divide), the depth's taken here once, 8 W / tan's once a frame (shade__proj_scale) and
     * the two multiplied, so that each coordinate is one 32 x 32-bit product and a rounding
     * shift. Depth's scale in [36, 63] and the frame's in [9, 31] keep the product's in
     * [13, 62], as recip_div_shl needs; the quotient is good to about 2^-27 of itself. */
    const shade_recip rd = recip_of32(depth); /* depth in [near, 2^31] */
    *x_q4 = recip_div_shl(ex, 0, recip_mul(rd, f->proj_kx));
    *y_q4 = -recip_div_shl(ey, 0, recip_mul(rd, f->proj_ky));
    /* near (in [2^4, 2^24]) 2^32 / depth from one 32-bit product: rd's scale less 32 lies in
     * [4, 31], as recip_div_shl needs, and depth >= near keeps the quotient <= 2^32 */
    const int64_t d = recip_div_shl(c->near, 32, rd);
    const int64_t lo = (int64_t)DEPTH_MIN << 16, hi = (int64_t)DEPTH_MAX << 16;
    *z = (uint32_t)(d < lo ? lo : d > hi ? hi : d);
}

/* The clipper's: its new vertices' depth rounded to whole z16 as the cache's are, so that
 * every polygon vertex's depth is a whole step of 2^16 (set-up's short products rely on it). */
void shade__project(const frame *f, const int64_t e[3], int32_t *x_q4, int32_t *y_q4, uint32_t *z)
{
    int64_t x, y;
    project(f, (int32_t)e[0], (int32_t)e[1], (uint32_t)-e[2], &x, &y, z);
    *x_q4 = clamp_screen(x), *y_q4 = clamp_screen(y);
    *z = (*z + 32768u) >> 16 << 16;
}

/* A normal into eye space, unit length. A rotation keeps a unit normal unit, to within the
 * rounding of its elements, so the common case costs a length check; a normal that is not
 * unit (a caller's data) or a matrix that is not a rotation takes the exact renormalisation. */
/* One row of a rotation times a unit q2_14 normal, q2_30, in wrapping 32-bit arithmetic: a
 * partial sum may pass 2^31, but the row is unit (to 2^-12), so the whole is below 2^31 in
 * magnitude and comes out exact. */
static int32_t rot_row_q30(const int32_t m[3], shade_vec3_q14 n)
{
    return (int32_t)((uint32_t)(m[0] * n.x) + (uint32_t)(m[1] * n.y) + (uint32_t)(m[2] * n.z));
}

/* q2_30 to q2_14, rounded, kept within +-1 (rounding may step just past it). */
static int16_t unit_q14(int32_t v)
{
    const int32_t r = shade_asr(v + (1 << 15), 16);
    return (int16_t)(r > SHADE_ONE_Q14 ? SHADE_ONE_Q14 : r < -SHADE_ONE_Q14 ? -SHADE_ONE_Q14 : r);
}

/* Inline in vertex_shade (the teapot's Gouraud frame -1.0 %, the micro:bit's 149.5 -> 149.0
 * instructions a covered pixel); flat's face normals call the copy below. */
/* Whether a q2_14 normal is unit to within 2^-12 (its squared length in q4_28: each square is
 * at most 2^30, so the sum fits unsigned). */
PER_VERTEX int near_unit_q14(shade_vec3_q14 n)
{
    const uint32_t len2 = (uint32_t)(n.x * n.x) + (uint32_t)(n.y * n.y) + (uint32_t)(n.z * n.z);
    return len2 > (1u << 28) - (1u << 17) && len2 < (1u << 28) + (1u << 17);
}

PER_VERTEX shade_vec3_q14 eye_normal(const objstate *o, shade_vec3_q14 n)
{
    const shade_mat3 *r = &o->normal_rot;
    shade_vec3_q14 out;
    if (o->rigid && near_unit_q14(n)) {
        out.x = unit_q14(rot_row_q30(r->m[0], n));
        out.y = unit_q14(rot_row_q30(r->m[1], n));
        out.z = unit_q14(rot_row_q30(r->m[2], n));
        return out;
    }
    const int64_t x = (int64_t)r->m[0][0] * n.x + (int64_t)r->m[0][1] * n.y + (int64_t)r->m[0][2] * n.z;
    const int64_t y = (int64_t)r->m[1][0] * n.x + (int64_t)r->m[1][1] * n.y + (int64_t)r->m[1][2] * n.z;
    const int64_t z = (int64_t)r->m[2][0] * n.x + (int64_t)r->m[2][1] * n.y + (int64_t)r->m[2][2] * n.z;
    shade_unit_q14(x, y, z, &out);
    return out;
}

/* A mesh's own normal made unit, for the fast model in the mesh's space (lit_fast): most are
 * unit already (eye_normal's check), and one that is not (a caller's data: the length may be
 * anything from 0 to 2 sqrt 3) would wrap phong_fast's squared length or overflow its
 * products. */
PER_VERTEX shade_vec3_q14 object_normal(shade_vec3_q14 n)
{
    if (!near_unit_q14(n))
        shade_unit_q14(n.x, n.y, n.z, &n);
    return n;
}

shade_vec3_q14 shade__eye_normal(const objstate *o, shade_vec3_q14 n)
{
    return eye_normal(o, n);
}

int shade__unit_fast_q14(int64_t x, int64_t y, int64_t z, shade_vec3_q14 *out)
{
    const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y, az = z < 0 ? -z : z;
    const uint64_t big = (uint64_t)(ax > ay ? (ax > az ? ax : az) : (ay > az ? ay : az));
    if (big == 0) {
        out->x = out->y = out->z = 0;
        return 0;
    }
    /* the largest component to [2^30, 2^31), so the squares' sum fits 64 bits and keeps 31 */
    const int sh = 33 - (int)recip_clz64(big); /* bit length - 31 */
    if (sh > 0)
        x = shade_asr64(x, (unsigned)sh), y = shade_asr64(y, (unsigned)sh), z = shade_asr64(z, (unsigned)sh);
    else
        x *= INT64_C(1) << -sh, y *= INT64_C(1) << -sh, z *= INT64_C(1) << -sh;
    const uint64_t len2 = (uint64_t)(x * x) + (uint64_t)(y * y) + (uint64_t)(z * z); /* [2^58, 3 2^60] */
    /* 1/|v| = rsqrt_q28(len2 / 2^32) / 2^30 / 2^16 (rsqrt_q28(X) = 2^30 / sqrt(X)) */
    const int64_t k = shade_rsqrt_q28((uint32_t)(len2 >> 32));
    /* component 2^14 / |v| = c k / 2^32 */
    const int64_t c[3] = {x, y, z};
    int16_t o[3];
    for (int i = 0; i < 3; i++) {
        const int64_t v = shade_round_shift(c[i] * k, 32);
        o[i] = (int16_t)(v > SHADE_ONE_Q14 ? SHADE_ONE_Q14 : v < -SHADE_ONE_Q14 ? -SHADE_ONE_Q14 : v);
    }
    out->x = o[0], out->y = o[1], out->z = o[2];
    return 1;
}

/* Cache entry i lit by the fast model at normal n (made unit there), the lights' directions dir in n's own
 * space (the eye's, or the mesh's: lights_to_object, where no light has a specular term). */
PER_VERTEX void lit_fast(frame *f, const objstate *o, shade_vec3_q14 n, const int32_t (*dir)[3], uint32_t i)
{
    uint32_t rgb[3]; /* q8_16 with half a step added */
    phong_fast_lit(&o->fl, dir, o->fl_spec, 2 * n.x, 2 * n.y, 2 * n.z, 2 * n.z, rgb);
    f->vc_rgb[i] = vc_rgb_from_q16(rgb[0] - 32768u, rgb[1] - 32768u, rgb[2] - 32768u); /* less the half step */
}

void shade__vertex_shade(frame *f, const objstate *o, const shade_mesh *m, uint32_t v)
{
    const uint32_t i = o->first_vertex + v;
    if (o->light_obj) { /* the fast model in the mesh's own space (lights_to_object) */
        lit_fast(f, o, object_normal(m->normals[v]), o->dir_obj, i);
        return;
    }
    const shade_vec3_q14 n = eye_normal(o, m->normals[v]);
    if (f->s->shading == SHADE_PHONG) {
        f->vc_n[i] = n;
    } else if (o->phong_fast) { /* directional lights, viewer at infinity: the fast model */
        lit_fast(f, o, n, o->fl.dir, i);
    } else {
        int64_t e[3];
        shade__eye_point(o, shade__mesh_point(m, v), e);
        const shade_vec3 p = {(int32_t)e[0], (int32_t)e[1], (int32_t)e[2]};
        const shade_vec3 n16 = {4 * n.x, 4 * n.y, 4 * n.z};
        int32_t rgb[3];
        shade_illuminate(&o->light, n16, p, rgb);
        f->vc_rgb[i] = vc_rgb_from_q16((uint32_t)rgb[0], (uint32_t)rgb[1], (uint32_t)rgb[2]);
    }
}

/* Inline here, where the vertex pass runs it for every vertex; measure.c calls the copy below. */
PER_VERTEX void vertex_place(const frame *f, const objstate *o, shade_vec3 p, vcache *c)
{
    int32_t e[3];
    eye_point(o, p, e);
    const uint8_t clip = outcode(f, e);
    if (clip == 0) {
        int64_t x, y;
        uint32_t z;
        project(f, e[0], e[1], 0u - (uint32_t)e[2], &x, &y, &z);
        /* inside the cache band by the outcode; the clamp only guards its rounding (and
         * stands for clamp_screen's too, whose bounds lie outside it) */
        c->x = (int16_t)(x > INT16_MAX ? INT16_MAX : x < -INT16_MAX ? -INT16_MAX : x);
        c->y = (int16_t)(y > INT16_MAX ? INT16_MAX : y < -INT16_MAX ? -INT16_MAX : y);
        c->z = (uint16_t)((z + 32768u) >> 16);
    } else {
        c->x = VC_CLIPPED;
        c->y = clip;
        c->z = 0;
    }
}

void shade__vertex_place(const frame *f, const objstate *o, shade_vec3 p, vcache *c)
{
    vertex_place(f, o, p, c);
}

/* A triangle mesh's back faces found ahead by their stored normals and offsets
 * (shade__face_away): each one's bit in f->facing left 0, each other's set and its vertices
 * marked needed (VC_NEEDED_Y), so that the vertex pass places only those; the polygon pass
 * takes the bits instead of testing such a face again. */
static void face_pass(frame *f, const objstate *o, const shade_mesh *m)
{
    vcache *vc = f->vc + o->first_vertex;
    const vcache unplaced = {VC_CLIPPED, VC_UNPLACED_Y, 0};
    for (uint32_t v = 0; v < m->vertex_count; v++) /* x and y: one 4-byte store */
        memcpy(&vc[v], &unplaced, 4);
    uint32_t *bits = f->facing + o->facing_word;
    const uint16_t *idx = m->indices;
    const shade_vec3_q14 *fn = m->face_normals;
    const int32_t *off = m->face_offsets;
    const uint32_t count = m->polygon_count;
    /* in locals: the marks' stores could alias o's fields */
    const int32_t ex = o->eye_obj[0], ey = o->eye_obj[1], ez = o->eye_obj[2];
    const int64_t slack = o->away_slack;
    const int16_t needed = VC_NEEDED_Y;
    for (uint32_t k0 = 0; k0 < count; k0 += 32) { /* a word of bits at a time */
        const uint32_t n = count - k0 < 32 ? count - k0 : 32;
        uint32_t word = 0;
        for (uint32_t k = 0; k < n; k++, idx += 3, fn++, off++)
            if (!shade__face_away_at(ex, ey, ez, slack, *fn, *off)) {
                word |= 1u << k;
                vc[idx[0]].y = needed, vc[idx[1]].y = needed, vc[idx[2]].y = needed;
            }
        bits[k0 >> 5] = word;
    }
}

/* Every vertex of mesh m into the cache from c on, or only the needed ones (face_pass); one
 * copy for each (needed a constant) and for each kind of position, the branch out of the loop. */
PER_VERTEX void place_vertices(const frame *f, const objstate *o, const shade_mesh *m, vcache *c, int needed)
{
    if (m->positions) /* q16 positions, or a quantised mesh's */
        for (uint32_t v = 0; v < m->vertex_count; v++, c++) {
            if (!needed || c->y == VC_NEEDED_Y)
                vertex_place(f, o, m->positions[v], c);
        }
    else
        for (uint32_t v = 0; v < m->vertex_count; v++, c++) {
            if (!needed || c->y == VC_NEEDED_Y)
                vertex_place(f, o, shade__mesh_point(m, v), c);
        }
}

void shade__vertex_pass(frame *f)
{
    const shade_scene *s = f->s;
    uint32_t total = 0;
    for (uint8_t i = 0; i < s->object_count; i++) {
        const objstate *o = &f->obj[i];
        const shade_mesh *m = s->objects[i].mesh;
        vcache *c = &f->vc[o->first_vertex];
        if (o->face_cull && shade__triangle_mesh(m)) { /* only the vertices some face needs */
            face_pass(f, o, m);
            place_vertices(f, o, m, c, 1);
        } else {
            place_vertices(f, o, m, c, 0);
        }
        total += m->vertex_count;
    }
    /* what a vertex holds until a drawn polygon needs it lit (frame.h) */
    if (s->shading == SHADE_GOURAUD)
        for (uint32_t v = 0; v < total; v++)
            f->vc_rgb[v] = VC_UNLIT_RGB;
    else if (s->shading == SHADE_PHONG)
        for (uint32_t v = 0; v < total; v++)
            f->vc_n[v].x = VC_UNLIT_N;
}
