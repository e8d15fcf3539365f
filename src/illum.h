/* illum.h - the illumination model's fast path, private to the renderer: directional lights
 * and a viewer at infinity, in 32-bit arithmetic but for two products. Phong runs it at every
 * pixel (span.c), Gouraud at every vertex (vertex.c); anything else takes shade_illuminate(). */
#ifndef SCANSHADE_ILLUM_H
#define SCANSHADE_ILLUM_H

#include "frame.h"

#define ILLUM_INLINE static inline __attribute__((always_inline))

static inline uint32_t mul_q15(uint32_t a, uint32_t b)
{
    return (a * b + (1u << 14)) >> 15;
}

/* x^n for x in q1_15 in [0, 1] by repeated squaring, 32-bit products, from n's lowest bit up:
 * the squarings below its lowest set bit, then the product starts as that power itself (1
 * times it, rounded, is it exactly) and takes each higher power whose bit is set, with no
 * squaring past the top bit. Shininess 32 is five squarings. */
static inline uint32_t pow_q15(uint32_t x, uint32_t n)
{
    if (n == 0)
        return 1u << 15;
    for (; !(n & 1u); n >>= 1)
        x = mul_q15(x, x);
    uint32_t r = x;
    for (n >>= 1; n != 0; n >>= 1) {
        x = mul_q15(x, x);
        if (n & 1u)
            r = mul_q15(r, x);
    }
    return r;
}

/* 1 / |n| in q16_16 from |n|^2 in q2_30. An interpolated normal is nearly unit (halfway
 * between unit vertex normals 20 degrees apart |n|^2 = 0.97), so there the series
 * 1 + e/2 + 3e^2/8 for |n|^2 = 1 - e, within 2^-14.5 for e < 1/32 (the table's
 * 2^-15 nearly), costs two products instead of a table and a Newton step; farther from unit the
 * full reciprocal root. */
static inline uint32_t rsqrt_near_unit_q16(uint32_t len2_q30)
{
    const int32_t t = (int32_t)((1u << 30) - len2_q30); /* e in q2_30 */
    if (t > -(1 << 22) && t < (1 << 25)) {
        /* floors (arithmetic shifts), not divisions: a division rounds toward zero and so
         * costs a sign fix-up per pixel, for a difference of one unit in the last place */
        const int32_t u = shade_asr(t, 10);                  /* e, q20: |u| < 2^15 */
        const uint32_t sq = (uint32_t)(u * u) >> 2;          /* e^2 in q38, < 2^30 */
        return (uint32_t)(65536 + shade_asr(t, 15)) + ((3u * sq) >> 25); /* 1 + e/2 + 3 e^2 / 8 */
    }
    /* from all of len2's bits: read as q4_28 it is 4 |n|^2, so the root's reciprocal is half.
     * len2 / 4 would drop the low ones, which for a normal a few units in the last place
     * long (where two far apart meet) are all it has: its squared length 6 was read as 4,
     * and N.L came out 1.06. (Keeping len2 / 4 above 2^28 cost the Phong loops 2 % in
     * registers; this costs nothing, and moves under 50 pixels of a model's Phong frame by
     * one step.) */
    return 2 * shade_rsqrt_q28(len2_q30);
}

/* The largest x (q1_15) with pow_q15(x, n) = 0: pow_q15 only grows with x, so a search. */
static inline uint32_t pow_q15_zero_max(uint32_t n)
{
    uint32_t lo = 0, hi = 32768; /* pow(lo) = 0 (n >= 1), pow(32768) = 32768 */
    while (hi - lo > 1) {
        const uint32_t mid = (lo + hi) / 2;
        if (pow_q15(mid, n) == 0)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

ILLUM_INLINE void fast_lights_load(fast_lights *fl, const objstate *o)
{
    const shade_lighting *l = &o->light;
    fl->count = l->count;
    fl->shininess = l->shininess;
    fl->pow_zero = o->pow_zero;
    for (int j = 0; j < 3; j++)
        fl->ambient[j] = l->ambient_q16[j];
    for (unsigned i = 0; i < fl->count; i++) {
        const shade_lit *li = &l->light[i];
        for (int j = 0; j < 3; j++) {
            fl->dir[i][j] = o->dir_q15[i][j];
            fl->diffuse[i][j] = li->diffuse_q8[j];
            fl->specular[i][j] = li->specular_q8[j];
        }
        fl->has_specular[i] = (li->specular_q8[0] | li->specular_q8[1] | li->specular_q8[2]) != 0;
    }
}

/* The illumination model for directional lights and a viewer at infinity, at the interpolated
 * normal n (q1_15, |n| <= 1): N = n / |n| by the reciprocal root, N.L per light, and R.V as
 * 2 (N.L) N.z - L.z since V = (0, 0, 1). Same terms and coefficients as shade_illuminate(),
 * in 32-bit arithmetic but for two products. Writes q8_16 plus half a step, clamped. n and the
 * lights' directions dir (fl->dir, or the same turned into a mesh's own space: vertex.c) in
 * one space; nz_eye is n's eye-space z, for the specular term (nz itself in eye space). */
ILLUM_INLINE void phong_fast(const fast_lights *fl, const int32_t (*dir)[3], unsigned count, int spec, int32_t nx,
                              int32_t ny, int32_t nz, int32_t nz_eye, uint32_t rgb[3])
{
    /* q2_30; squared unsigned, so that even a normal past 1 (none is) could not overflow */
    const uint32_t len2 = (uint32_t)nx * (uint32_t)nx + (uint32_t)ny * (uint32_t)ny + (uint32_t)nz * (uint32_t)nz;
    const int64_t k = rsqrt_near_unit_q16(len2); /* 1 / |n|, q16_16 */
    int32_t c0 = fl->ambient[0], c1 = fl->ambient[1], c2 = fl->ambient[2];
    for (unsigned i = 0; i < count; i++) {
        const int32_t *d = dir[i];
        /* |n.l| <= |n| |l| <= 1, so the q2_30 sum fits */
        const int32_t dot = (int32_t)((uint32_t)(nx * d[0]) + (uint32_t)(ny * d[1]) + (uint32_t)(nz * d[2]));
        const int32_t ndotl = (int32_t)((dot * k) >> 31); /* N.L, q1_15 */
        if (ndotl <= 0)
            continue;
        /* N.L may pass 1 by the root's error (2^-14), and the largest coefficient (2^17 - 1)
         * times a little over 2^14 passes 2^31: the products unsigned, where they fit */
        const uint32_t ndotl_q14 = (uint32_t)(ndotl + 1) >> 1;
        c0 += (int32_t)(((uint32_t)fl->diffuse[i][0] * ndotl_q14) >> 6);
        c1 += (int32_t)(((uint32_t)fl->diffuse[i][1] * ndotl_q14) >> 6);
        c2 += (int32_t)(((uint32_t)fl->diffuse[i][2] * ndotl_q14) >> 6);
        if (spec && fl->has_specular[i]) {
            const int32_t nzu = (int32_t)((nz_eye * k) >> 16);      /* N.z, q1_15 */
            const int32_t rv = ((ndotl * nzu) >> 14) - fl->dir[i][2]; /* R.V, q1_15 */
            if (rv > (int32_t)fl->pow_zero) { /* below, pow_q15 gives 0: skipped */
                const int32_t sp = (int32_t)(pow_q15((uint32_t)(rv > 32768 ? 32768 : rv), fl->shininess) + 1) >> 1;
                c0 += (fl->specular[i][0] * sp) >> 6;
                c1 += (fl->specular[i][1] * sp) >> 6;
                c2 += (fl->specular[i][2] * sp) >> 6;
            }
        }
    }
    /* every term is >= 0 (light.c keeps the coefficients so, and a term is added only where
     * N.L or R.V is positive), so only the top needs a clamp */
    rgb[0] = (uint32_t)(c0 > INTENSITY_MAX ? INTENSITY_MAX : c0) + 32768u;
    rgb[1] = (uint32_t)(c1 > INTENSITY_MAX ? INTENSITY_MAX : c1) + 32768u;
    rgb[2] = (uint32_t)(c2 > INTENSITY_MAX ? INTENSITY_MAX : c2) + 32768u;
}

/* The fast model for a vertex or a face, one light without a specular term (the common
 * case) in its own unrolled copy. */
ILLUM_INLINE void phong_fast_lit(const fast_lights *fl, const int32_t (*dir)[3], int spec, int32_t nx, int32_t ny,
                                  int32_t nz, int32_t nz_eye, uint32_t rgb[3])
{
    if (fl->count == 1 && !spec)
        phong_fast(fl, dir, 1, 0, nx, ny, nz, nz_eye, rgb);
    else
        phong_fast(fl, dir, fl->count, spec, nx, ny, nz, nz_eye, rgb);
}

#endif
