/* step.h - constant-increment stepping, private to the renderer (and its tests).
 *
 * Down an edge, per scanline:  I' = I + dI,  dI = (I2 - I1) / (y2 - y1)   (one reciprocal an edge)
 * Along a span, per pixel:     I' = I + dI,  dI = (Ib - Ia) / (xb - xa)   (one reciprocal a span)
 *
 * The steps are rounded to nearest (to within a unit: recip.h), so after k steps a value is
 * within k units of the direct formula. The formats keep that under half an output step for k <= SHADE_MAX_SIZE: q8_16
 * intensities (output step 2^16), q2_30 normals (output q2_14: 2^16), q2_30 depth (output the
 * uint16 depth row: 2^14). Edge x needs none of this: it is stepped exactly (frame.h, dda).
 */
#ifndef SCANSHADE_STEP_H
#define SCANSHADE_STEP_H

#include "recip.h"
#include "scanshade/fixed.h"

/* Per-scanline step of a value from a0 at y0 to a1 at y0 + dy_q4 (q28_4, > 0; r_dy its
 * reciprocal), wrapping modulo 2^32 like the stepping itself (depth spans the whole uint32
 * range). */
static inline int32_t step_edge_delta(int64_t a0, int64_t a1, shade_recip r_dy)
{
    return (int32_t)(uint32_t)recip_div((a1 - a0) * 16, r_dy);
}

/* The value off_q4 (q28_4, >= 0) below a0's y, by the ratio of y directly (an edge may start
 * rows below its top vertex when it enters the frame from above), modulo 2^32 too. */
static inline int32_t step_edge_start(int64_t a0, int64_t a1, shade_recip r_dy, int32_t off_q4)
{
    return (int32_t)(uint32_t)(a0 + recip_div((a1 - a0) * off_q4, r_dy));
}

/* The per-scanline step as step_edge_delta gives it, and into *start the value off_q4 (< 16)
 * below a0 from that step before it is cut to 32 bits: a0 + dI off / 16, within two units of
 * step_edge_start (the step is within one, and off / 16 < 1), for one product instead of a
 * second division by the reciprocal. */
static inline int32_t step_edge_delta_start(int64_t a0, int64_t a1, shade_recip r_dy, int32_t off_q4, int32_t *start)
{
    const int64_t d = recip_div((a1 - a0) * 16, r_dy); /* below 2^41: |a1 - a0| < 2^33, dy >= 1 */
    *start = (int32_t)(uint32_t)(a0 + shade_asr64(d * off_q4, 4));
    return (int32_t)(uint32_t)d;
}

/* 2^46 / w for a span w_q16 in [1, 2^15) pixels wide (so the result is at most 2^30), from
 * below and within a few units, without a 64-bit division: w normalised to [2^31, 2^32) and
 * its reciprocal's mantissa (recip.h) scaled back. */
static inline int64_t step_span_recip(int64_t w_q16)
{
    const uint32_t w = (uint32_t)w_q16;
    const unsigned s = recip_clz64(w) - 32; /* 1..15 */
    return (int64_t)(recip_mantissa(w << s) >> (17 - s)); /* 2^46 / w = (2^63 / (w 2^s)) 2^(s - 17) */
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
