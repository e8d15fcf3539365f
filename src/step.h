/* step.h - constant-increment stepping, private to the renderer (and its tests).
 *
 * Down an edge, per scanline:  I' = I + dI,  dI = (I2 - I1) / (y2 - y1)   (one division)
 * Along a span, per pixel:     I' = I + dI,  dI = (Ib - Ia) / (xb - xa)   (one reciprocal)
 *
 * The steps are rounded to nearest, so after k steps a value is within k/2 units of the direct
 * formula. The formats keep that under half an output step for k <= SHADE_MAX_SIZE: q8_16
 * intensities (output step 2^16), q2_30 normals (output q2_14: 2^16), q2_30 depth (output the
 * uint16 depth row: 2^14). Edge x needs none of this: it is stepped exactly (frame.h, dda).
 */
#ifndef SCANSHADE_STEP_H
#define SCANSHADE_STEP_H

#include "scanshade/fixed.h"

/* Per-scanline step of a value from a0 at y0 to a1 at y0 + dy_q4 (q28_4, > 0), wrapping
 * modulo 2^32 like the stepping itself (depth spans the whole uint32 range). */
static inline int32_t step_edge_delta(int64_t a0, int64_t a1, int32_t dy_q4)
{
    return (int32_t)(uint32_t)shade_div_round((a1 - a0) * 16, dy_q4);
}

/* The value off_q4 (q28_4, >= 0) below a0's y, by the ratio of y directly (an edge may start
 * rows below its top vertex when it enters the frame from above), modulo 2^32 too. */
static inline int32_t step_edge_start(int64_t a0, int64_t a1, int32_t dy_q4, int32_t off_q4)
{
    return (int32_t)(uint32_t)(a0 + shade_div_round((a1 - a0) * off_q4, dy_q4));
}

/* Leading zeros of w > 0. */
static inline unsigned step_clz32(uint32_t w)
{
#if defined(__GNUC__)
    return (unsigned)__builtin_clz(w);
#else
    unsigned n = 0;
    for (; !(w & 0x80000000u); w <<= 1)
        n++;
    return n;
#endif
}

/* 2^46 / w for a span w_q16 in [1, 2^15) pixels wide (so the result is at most 2^30), from
 * below and within 2^-27 of it, without a 64-bit division (a library call on a Cortex-M):
 * w normalised to wn in [2^31, 2^32), a 16-bit estimate of 2^63 / wn from one 32-bit
 * division, then one Newton step R' = R (2 - wn R / 2^63), which squares the error. */
static inline int64_t step_span_recip(int64_t w_q16)
{
    const uint32_t w = (uint32_t)w_q16;
    const unsigned s = step_clz32(w);                     /* 1..15 */
    const uint32_t wn = w << s;
    const uint32_t r0 = (0xFFFFFFFFu / ((wn >> 16) + 1u)) << 15; /* below 2^63 / wn by < 2^-14 */
    const uint64_t e = (UINT64_C(1) << 63) - (uint64_t)wn * r0;   /* >= 0, below 2^49 */
    const uint32_t r1 = r0 + (uint32_t)(((uint64_t)r0 * (uint32_t)(e >> 31)) >> 32);
    return (int64_t)(r1 >> (17 - s)); /* 2^46 / w = (2^63 / wn) 2^(s - 17) */
}

/* Per-pixel step from a at the left edge to b at the right edge; |b - a| < 2^32. */
static inline int32_t step_span_delta(int32_t a, int32_t b, int64_t recip)
{
    return shade_sat32(shade_round_shift(((int64_t)b - a) * recip, 30));
}

/* The value at the first pixel centre, off_q16 (>= 0) right of the left edge. */
static inline int32_t step_span_start(int32_t a, int32_t delta, int64_t off_q16)
{
    return shade_sat32(a + shade_asr64((int64_t)delta * off_q16, 16));
}

/* One step, wrapping instead of overflowing (values that could wrap are never displayed). */
static inline int32_t step_add(int32_t v, int32_t d)
{
    return (int32_t)((uint32_t)v + (uint32_t)d);
}

#endif
