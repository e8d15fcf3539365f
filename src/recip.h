/* recip.h - division by multiplication, private to the renderer (and its tests).
 *
 * A Cortex-M has no 64-bit divide (the M0 not even a 32-bit one): every int64_t quotient is a
 * library call of a hundred or more instructions. Set-up divides many values by the same
 * divisor (a triangle's area, an edge's height, a vertex's depth), so it takes the divisor's
 * reciprocal once, with one 32-bit division and a Newton step, and multiplies:
 *
 *     1/d = m / 2^sh,  m in [2^31, 2^32),  good to 2^-29 of itself (and never above it)
 *     n/d = n m / 2^sh, rounded to nearest, for |n| < 2^63
 *
 * The quotient can then differ from the exactly rounded one by a unit in the last place now
 * and then; nothing here needs more (edge x, which must be exact, steps by its own DDA).
 */
#ifndef SCANSHADE_RECIP_H
#define SCANSHADE_RECIP_H

#include "scanshade/fixed.h" /* shade_asr */

#include <stdint.h>

/* 32 x 32 -> 64-bit products. A Cortex-M0 has only a 32 x 32 -> 32 multiply, and GCC makes
 * every 64-bit product there a call to the general 64 x 64 __aeabi_lmul (about 40
 * instructions with the call); from the four 16 x 16 partial products inline it is about 15.
 * Other targets have the single instruction (UMULL, SMULL, x86-64 MUL) and use it. The
 * halves form is exact, and tests/test_step.c holds it to the plain product. */
static inline uint64_t recip_umul_halves(uint32_t a, uint32_t b)
{
    const uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    const uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    const uint32_t mid = lh + hl, mid_carry = mid < lh; /* a carry out of mid is 2^48 */
    const uint32_t lo = ll + (mid << 16), lo_carry = lo < ll;
    const uint32_t hi = hh + (mid >> 16) + (mid_carry << 16) + lo_carry;
    return (uint64_t)hi << 32 | lo;
}

static inline uint64_t recip_umul(uint32_t a, uint32_t b)
{
#if defined(__ARM_ARCH_6M__)
    return recip_umul_halves(a, b);
#else
    return (uint64_t)a * b;
#endif
}

/* The signed product from the unsigned one: read as unsigned, a negative factor brought 2^32
 * times the other factor too much. Set-up's factors are often small (screen differences in
 * q28_4 below 2^15): two such multiply in 32 bits, and one such b by a's two halves,
 * (a_hi 2^16 + a_lo) b with a_lo b below 2^31 in magnitude. */
static inline int64_t recip_smul_halves_full(int32_t a, int32_t b)
{
    const uint64_t u = recip_umul_halves((uint32_t)a, (uint32_t)b);
    const uint32_t hi = (uint32_t)(u >> 32) - (a < 0 ? (uint32_t)b : 0u) - (b < 0 ? (uint32_t)a : 0u);
    return (int64_t)((uint64_t)hi << 32 | (uint32_t)u);
}

static inline int64_t recip_smul_halves(int32_t a, int32_t b)
{
    if ((uint32_t)b + 0x8000u < 0x10000u) {
        if ((uint32_t)a + 0x8000u < 0x10000u)
            return (int64_t)(a * b);
        const int32_t lo = (int32_t)((uint32_t)a & 0xFFFFu) * b, hi = shade_asr(a, 16) * b;
        return (int64_t)hi * 65536 + lo;
    }
    return recip_smul_halves_full(a, b);
}

static inline int64_t recip_smul(int32_t a, int32_t b)
{
#if defined(__ARM_ARCH_6M__)
    return recip_smul_halves(a, b);
#elif defined(__arm__) && defined(__ARM_ARCH_ISA_THUMB) && __ARM_ARCH_ISA_THUMB >= 2
    /* one SMULL: where GCC knew a factor was not negative it made a UMULL and an MLA of the
     * signed product (an385 Gouraud 115.9 -> 114.3 instructions a covered pixel). A value,
     * nothing else: GCC may move or drop it like any expression. */
    uint32_t lo, hi;
    __asm__("smull %0, %1, %2, %3" : "=r"(lo), "=r"(hi) : "r"(a), "r"(b));
    return (int64_t)((uint64_t)hi << 32 | lo);
#else
    return (int64_t)a * b;
#endif
}

/* a b for factors that are seldom small (a vertex's coordinates and its matrix): on an M0 from
 * the halves without recip_smul_halves's tests for small ones, which would only cost there. */
static inline int64_t recip_smul_wide(int32_t a, int32_t b)
{
#if defined(__ARM_ARCH_6M__)
    return recip_smul_halves_full(a, b);
#else
    return (int64_t)a * b;
#endif
}

/* a b for a 64-bit a, modulo 2^64 (exact when the product fits 64 bits). On an M0 the inline
 * 32 x 32 form when a fits 32 bits, as it nearly always does where this is used, and the
 * library's product otherwise. (An inline 64 x 32 form from a's halves was measured too: with
 * the M0's eight low registers it spilled, and cost more than the call.) */
static inline int64_t recip_smul64_m0(int64_t a, int32_t b)
{
    if ((uint64_t)a + (UINT64_C(1) << 31) < (UINT64_C(1) << 32))
        return recip_smul_halves((int32_t)a, b);
    return (int64_t)((uint64_t)a * (uint64_t)(int64_t)b);
}

static inline int64_t recip_smul64(int64_t a, int32_t b)
{
#if defined(__ARM_ARCH_6M__)
    return recip_smul64_m0(a, b);
#else
    return (int64_t)((uint64_t)a * (uint64_t)(int64_t)b);
#endif
}

typedef struct shade_recip {
    uint32_t m;  /* the reciprocal's mantissa, in (2^30, 2^32) */
    unsigned sh; /* and its scale, in [32, 94]: 1/d = m / 2^sh */
} shade_recip;

/* Leading zeros of w > 0 by halving the word that holds the top bit. A Cortex-M0 has no CLZ:
 * GCC's builtin is two library calls there (__clzdi2, __clzsi2), and this is fewer
 * instructions. tests/test_step.c holds it to the builtin. */
static inline unsigned recip_clz64_halving(uint64_t w)
{
    uint32_t x = (uint32_t)(w >> 32);
    unsigned n = 0;
    if (!x)
        x = (uint32_t)w, n = 32;
    if (!(x >> 16)) x <<= 16, n += 16;
    if (!(x >> 24)) x <<= 8, n += 8;
    if (!(x >> 28)) x <<= 4, n += 4;
    if (!(x >> 30)) x <<= 2, n += 2;
    return n + !(x >> 31);
}

/* Leading zeros of w > 0. */
static inline unsigned recip_clz64(uint64_t w)
{
#if defined(__ARM_ARCH_6M__)
    return recip_clz64_halving(w);
#elif defined(__GNUC__)
    return (unsigned)__builtin_clzll(w);
#else
    unsigned n = 0;
    for (; !(w & (UINT64_C(1) << 63)); w <<= 1)
        n++;
    return n;
#endif
}

/* floor((2^32 - 1) / d) for d in (2^15, 2^16], without a division: a tangent to 2^32 / d from
 * below (within 11 %), three refinements y += (2^32 - 1 - y d) y / 2^32 in 32-bit products
 * (each squares the error and stays below the quotient, so the remainder never goes
 * negative), and then at most one step more. For a Cortex-M0, whose 32-bit division is a
 * library call of about 125 instructions for this one; this is about 30. tests/test_step.c
 * holds it to the division at every d. */
static inline uint32_t recip_q16_newton(uint32_t d)
{
    uint32_t y = 174762u - ((57u * d) >> 5);
    y += ((0xFFFFFFFFu - y * d) >> 14) * (y >> 1) >> 17;
    y += ((0xFFFFFFFFu - y * d) >> 11) * (y >> 1) >> 20;
    y += ((0xFFFFFFFFu - y * d) >> 5) * (y >> 1) >> 26;
    return y + (0xFFFFFFFFu - y * d >= d);
}

/* 2^63 / dn for dn in [2^31, 2^32), from below, to within 2^-29: a 16-bit estimate from one
 * 32-bit division, then R' = R (2 - dn R / 2^63), which squares its error. Below 2^32 even
 * for dn = 2^31. */
static inline uint32_t recip_mantissa(uint32_t dn)
{
#if defined(__ARM_ARCH_6M__)
    const uint32_t r0 = recip_q16_newton((dn >> 16) + 1u) << 15; /* the same quotient */
#else
    const uint32_t r0 = (0xFFFFFFFFu / ((dn >> 16) + 1u)) << 15; /* below 2^63 / dn by < 2^-14 */
#endif
    const uint64_t e = (UINT64_C(1) << 63) - recip_umul(dn, r0);  /* >= 0, below 2^49 */
    return r0 + (uint32_t)(recip_umul(r0, (uint32_t)(e >> 31)) >> 32);
}

/* The reciprocal of d, 0 < d < 2^63. */
static inline shade_recip recip_of(uint64_t d)
{
    const unsigned s = recip_clz64(d);
    const uint64_t dn64 = d << s; /* [2^63, 2^64) */
    uint32_t dn = (uint32_t)(dn64 >> 32);
    dn += (dn64 & 0xFFFFFFFFu) != 0 && dn != 0xFFFFFFFFu; /* rounded up: d's top 32 bits */
    /* 1/d = 2^s / dn64 = 2^s / (dn 2^32) = (2^63 / dn) / 2^(95 - s) */
    const shade_recip r = {recip_mantissa(dn), 95 - s};
    return r;
}

/* The same for 0 < d < 2^32 (an edge's height, a vertex's depth), from its one word: with
 * s = clz64(d) = 32 + clz32(d), d << s has d << clz32(d) on top and nothing below, so nothing
 * rounds up and the two agree exactly (tests/test_step.c holds them to each other); a
 * Cortex-M counts a 32-bit word's leading zeros and shifts it in a few instructions where the
 * 64-bit forms take a dozen. */
static inline shade_recip recip_of32(uint32_t d)
{
#if defined(__ARM_ARCH_6M__)
    const unsigned s = recip_clz64_halving(d) - 32;
#elif defined(__GNUC__)
    const unsigned s = (unsigned)__builtin_clz(d);
#else
    const unsigned s = recip_clz64(d) - 32;
#endif
    const shade_recip r = {recip_mantissa(d << s), 63 - s};
    return r;
}

/* The reciprocal of a d b from those of a and b (1/(ab) = ma mb / 2^(sha + shb)), within
 * 2^-27; the scales must leave sh - 32 below 64 (for a depth and a tan they do: recip_div). */
static inline shade_recip recip_mul(shade_recip a, shade_recip b)
{
    const shade_recip r = {(uint32_t)(recip_umul(a.m, b.m) >> 32), a.sh + b.sh - 32};
    return r;
}

/* n / d as a reciprocal's mantissa and scale (n / d = m / 2^sh, m in [2^31, 2^32)), from d's
 * reciprocal r, for n r.m in [2^32, 2^64) and r.sh above n r.m's bit length less 32: the
 * product's top 32 bits, so to within 2^-31 of itself more than r's own error. */
static inline shade_recip recip_scaled(shade_recip r, uint64_t n)
{
    const uint64_t v = n * r.m;
    const unsigned drop = 32u - recip_clz64(v); /* v's bits past 32 */
    const shade_recip q = {(uint32_t)(v >> drop), r.sh - drop};
    return q;
}

/* v / 2^k rounded half up, 1 <= k <= 62 and v < 2^63, from v's 32-bit halves: the shift's
 * result plus the bit below it, (v + 2^(k-1)) >> k = (v >> k) + (v >> (k - 1) & 1). A
 * Cortex-M shifts 64 bits by a variable count with a branchy sequence of a dozen or more
 * instructions, twice for the add and the shift (an M0's set-up measured 33 a call), and
 * this is fewer; a host's 64-bit shift is one instruction. tests/test_step.c holds the two
 * to each other. */
static inline uint64_t recip_shr_round_halves(uint64_t v, unsigned k)
{
    const uint32_t lo = (uint32_t)v, hi = (uint32_t)(v >> 32);
    if (k >= 32) {
        const unsigned s = k - 32; /* the quotient fits 32 bits */
        return s == 0 ? (uint64_t)hi + (lo >> 31) : (uint64_t)(hi >> s) + (hi >> (s - 1) & 1u);
    }
    uint32_t qlo = lo >> k | hi << (32 - k); /* k in [1, 31] */
    uint32_t qhi = hi >> k;
    const uint32_t up = lo >> (k - 1) & 1u;
    qlo += up;
    qhi += qlo < up;
    return (uint64_t)qhi << 32 | qlo;
}

static inline uint64_t recip_shr_round(uint64_t v, unsigned k)
{
#if defined(__arm__)
    return recip_shr_round_halves(v, k);
#else
    return (v + (UINT64_C(1) << (k - 1))) >> k;
#endif
}

/* n / d rounded to nearest (halves away from zero, up to the last unit), |n| < 2^63, by the
 * reciprocal r of d. */
#if defined(__arm__) /* a call per quotient costs a Cortex-M more than its code (GCC would not inline it) */
#define RECIP_DIV_INLINE static inline __attribute__((always_inline))
#else
#define RECIP_DIV_INLINE static inline
#endif
/* |n| / d rounded to nearest, for a = |n| < 2^63: recip_div's quotient before its sign
 * (always inline, so that recip_div is the one body it was for GCC's inlining). */
static inline __attribute__((always_inline)) uint64_t recip_div_mag_halves(uint64_t a, shade_recip r)
{
    /* a m = hi 2^32 + (lo mod 2^32), 95 bits, from two 32 x 32 -> 64-bit products */
    const uint64_t lo = recip_umul((uint32_t)a, r.m);
#if defined(__ARM_ARCH_6M__)
    /* the M0 builds each product from four: the high one only when a has high bits */
    const uint64_t hi = (a >> 32 ? recip_umul((uint32_t)(a >> 32), r.m) : 0u) + (lo >> 32);
#else
    const uint64_t hi = recip_umul((uint32_t)(a >> 32), r.m) + (lo >> 32);
#endif
    const unsigned k = r.sh - 32; /* the quotient is hi / 2^k, to within a unit */
    return k == 0 ? hi + ((uint32_t)lo >> 31) : recip_shr_round(hi, k);
}

static inline __attribute__((always_inline)) uint64_t recip_div_mag(uint64_t a, shade_recip r)
{
#if defined(__SIZEOF_INT128__) && !defined(__arm__)
    /* A 64-bit host takes a m as one 64 x 64 -> 128-bit product: the same quotient as the
     * halves' form below, since floor((floor(a m / 2^32) + 2^(k-1)) / 2^k) = floor((a m +
     * 2^(sh-1)) / 2^sh) for k >= 1 (a m less its low 32 bits and 2^(sh-1) are whole multiples
     * of 2^32, so no multiple of 2^sh lies between the two sums), and for k = 0 the halves'
     * form is that too (tests/test_step.c holds the two to each other). Set-up's eight
     * quotients a triangle: the sphere's Gouraud frame -0.8 %, the teapot's -0.6 %. */
    const unsigned __int128 p = (unsigned __int128)a * r.m;
    return (uint64_t)((p + ((unsigned __int128)1 << (r.sh - 1))) >> r.sh);
#else
    return recip_div_mag_halves(a, r);
#endif
}

/* |n| as unsigned, defined for INT64_MIN too; and quotient q of |n| given n's sign, negated
 * once more when flip is set. */
static inline uint64_t recip_mag64(int64_t n)
{
    return n < 0 ? 0 - (uint64_t)n : (uint64_t)n;
}

static inline int64_t recip_flip_sign(int64_t n, int flip, uint64_t q)
{
    return (n < 0) != (flip != 0) ? -(int64_t)q : (int64_t)q;
}

/* n / d, or -n / d when flip, with the one sign test for both (set-up's gradients take the
 * sign of the area too). */
RECIP_DIV_INLINE int64_t recip_div_flip(int64_t n, int flip, shade_recip r)
{
    return recip_flip_sign(n, flip, recip_div_mag(recip_mag64(n), r));
}

#if defined(__SIZEOF_INT128__) && !defined(__arm__)
/* recip_div_mag's quotient for a scale sh of at most 64 from the mantissa shifted to
 * M = m 2^(64 - sh) (below 2^64, as m < 2^32 and sh >= 32): floor((a M + 2^63) / 2^64) is
 * floor((a m + 2^(sh-1)) / 2^sh) exactly, both fractions being the other's numerator and
 * denominator times 2^(64 - sh). The quotient is then the 128-bit sum's high word, with no
 * shift by a variable: set-up's gradients (whose scale is above 64 only for a triangle of
 * 2^24 pixels or more) take it. */
static inline __attribute__((always_inline)) int64_t recip_div_flip_m64(int64_t n, int flip, uint64_t M)
{
    const uint64_t q = (uint64_t)(((unsigned __int128)recip_mag64(n) * M + ((unsigned __int128)1 << 63)) >> 64);
    return recip_flip_sign(n, flip, q);
}
#endif

/* Its own two lines rather than recip_div_flip(n, 0, r), the same after folding: written that
 * way, GCC's inliner moved the projection out of the host's vertex pass (bunny +3.5 %). */
RECIP_DIV_INLINE int64_t recip_div(int64_t n, shade_recip r)
{
    const uint64_t q = recip_div_mag(n < 0 ? 0 - (uint64_t)n : (uint64_t)n, r);
    return n < 0 ? -(int64_t)q : (int64_t)q;
}

/* |v| as unsigned, defined for INT32_MIN too. */
static inline uint32_t recip_mag32(int32_t v)
{
    return v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
}

/* recip_div(a 2^t, r) for |a| < 2^31 and sh - t in [1, 62], from one 32 x 32-bit product:
 * a 2^t m / 2^sh rounded is a m / 2^(sh - t) rounded, exactly (both are floor((a 2^t m +
 * 2^(sh - 1)) / 2^sh)), where recip_div's 64-bit numerator takes two products and a longer
 * shift on a Cortex-M. tests/test_step.c holds the two to each other. */
static inline int64_t recip_div_shl(int32_t a, unsigned t, shade_recip r)
{
    const uint64_t q = recip_shr_round(recip_umul(recip_mag32(a), r.m), r.sh - t);
    return a < 0 ? -(int64_t)q : (int64_t)q;
}

#endif
