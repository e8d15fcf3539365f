/* span.c - one scanline: every active polygon's spans on the row, filled by the loop of the
 * scene's shading mode, then each polygon stepped down to the next row (or retired).
 *
 * The span loops are one short function per mode, each specialised per pixel format, and live
 * in this file with the row code so that they inline into it. Everything a loop reads is in
 * locals: stores through a byte pointer could alias anything else.
 */
#include "frame.h"
#include "illum.h"
#include "pack565.h"
#include "step.h"


#define ALWAYS_INLINE static inline __attribute__((always_inline))
/* the attribute loops run 0, 3 or 6 times, known at compile time: unrolled */
#define UNROLL _Pragma("GCC unroll 6")

/* What a row's spans add up, kept in the walker's locals rather than in the frame: every
 * pixel store goes through a byte pointer, which could alias the frame's fields and would
 * force them through memory span after span. */
typedef struct rowacc {
    int32_t hi;              /* every pixel written lies left of this (frame.h, touch_hi) */
    uint32_t spans;          /* for the stats: */
    uint32_t untested;       /* the pixels of untested spans, each one drawn and newly covered */
    uint32_t tested, tfresh; /* those of tested spans, and how many of them covered a pixel
                                nothing had (one count fewer for the common untested span) */
} rowacc;

/* ---- pixels -------------------------------------------------------------------------------- */

/* An RGB565 word into the row most significant byte first, as a display takes it: one
 * halfword store. */
ALWAYS_INLINE void store_565(uint8_t *px, uint16_t v)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    v = __builtin_bswap16(v);
#endif
    ROW_STORE16(px, v);
}

/* A pixel from q8_16 channels that already carry half an output step, so >> rounds. */
ALWAYS_INLINE void put_pixel(uint8_t *px, shade_format fmt, uint32_t r, uint32_t g, uint32_t b)
{
    if (fmt == SHADE_RGB565) /* each 8-bit channel rounded to nearest into its field */
        store_565(px, (uint16_t)(shade__rgb565_r[r >> 16] | shade__rgb565_g[g >> 16] | shade__rgb565_b[b >> 16]));
    else
        shade_pack_pixel(px, fmt, r >> 16, g >> 16, b >> 16);
}

/* Gouraud's RGB565 pixel: the channels are already in the fields' units (frame.h), with half a
 * step added, so each field is its channel's integer part. */
ALWAYS_INLINE uint32_t word_565(uint32_t r, uint32_t g, uint32_t b)
{
    return (r >> 16) << 11 | (g >> 16) << 5 | b >> 16;
}

ALWAYS_INLINE void put_565(uint8_t *px, uint32_t r, uint32_t g, uint32_t b)
{
    store_565(px, (uint16_t)word_565(r, g, b));
}

/* A host (little-endian, not a Cortex-M) stores an untested span's pixels two at a time: it
 * stores 8 bytes anywhere, where a Cortex-M0 cannot store unaligned at all. Two depths are
 * one 64-bit number, the first in the low half, and one 64-bit add steps both: with D the
 * true step of two pixels, hi 2^32 + lo + D 2^32 + D = (hi + D) 2^32 + (lo + D), whose halves
 * are the next pair's exactly as long as lo + D lies in [0, 2^32), which it does at every
 * pixel of the span (depth stays in range there). Past the span's end the sum may carry,
 * unread. The pairs take spans of PAIR_MIN pixels or more, whose true step is below 2^31
 * (their depths differ by less than 2^32 over two steps), so dz as int32 is it. */
#if !defined(__arm__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define WIDE_STORES 1
/* Spans shorter than this take the one-pixel loop: for them the pairs' set-up and odd first
 * pixel cost more than the pairs save (callgrind: the sphere's Gouraud frame 1,355,421 ->
 * 1,321,134 instructions, flat 896,461 -> 888,369, the teapot's 3,874,026 -> 3,847,685, the
 * cost model's s 113.2 -> 106.6; 4, 8 and 12 measured each a little worse). */
#define PAIR_MIN 6
ALWAYS_INLINE uint64_t wide_pair(uint32_t z, uint32_t dz)
{
    return (uint64_t)z | (uint64_t)(z + dz) << 32;
}
ALWAYS_INLINE uint64_t wide_depth_step(uint32_t dz)
{
    const uint64_t d = (uint64_t)(2 * (int64_t)(int32_t)dz);
    return (d << 32) + d;
}
#else
#define WIDE_STORES 0
#endif

/* ---- the three span loops: a tested one returns the pixels it covered first, an untested
 * one 0 (its caller counts the span's n) ----------------------------------------------------- */

/* Each loop comes in two kinds: `tested` compares every pixel with the depth row; untested
 * is for a span that lands where nothing on this row has been drawn yet (the common case for a
 * closed mesh: its spans on a row abut but do not overlap), which needs no test at all. */

/* Flat: one pixel for the polygon, packed at its activation. */
ALWAYS_INLINE uint32_t flat_loop(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z, uint32_t dz, const uint8_t pix[4],
                                 shade_format fmt, unsigned bpp, int tested)
{
    uint8_t c[3];
    memcpy(c, pix, 3);
    uint16_t c16; /* an RGB565 pixel's two bytes, one halfword store */
    memcpy(&c16, c, 2);
    uint32_t fresh = 0;
#if WIDE_STORES
    if (fmt == SHADE_RGB565 && !tested && n >= PAIR_MIN) {
        /* two pixels a step: their depths in one 8-byte store, their pixels in one 4-byte one
         * (wide_pair, wide_depth_step); an odd pixel first */
        if (n & 1) {
            *zr++ = z, z += dz;
            ROW_STORE16(px, c16), px += 2;
        }
        uint32_t c32; /* the pixel twice (active.c) */
        memcpy(&c32, pix, 4);
        uint64_t zz = wide_pair(z, dz);
        const uint64_t dzz = wide_depth_step(dz);
        const size_t pairs = (uint32_t)n >> 1;
        px += pairs * 4, zr += pairs * 2;
        for (intptr_t i = -(intptr_t)pairs; i < 0; i++, zz += dzz) {
            memcpy(zr + 2 * i, &zz, 8);
            memcpy(px + 4 * i, &c32, 4);
        }
        return 0;
    }
#endif
    px += (size_t)n * bpp, zr += n; /* counted up to 0, as gouraud_loop is */
    for (intptr_t i = -(intptr_t)n; i < 0; i++, z += dz) {
        const uint32_t old = zr[i];
        if (!tested || z > old) {
            fresh += tested && old == 0;
            zr[i] = z;
            if (fmt == SHADE_RGB565)
                ROW_STORE16(px + 2 * i, c16);
            else
                for (unsigned k = 0; k < bpp; k++)
                    px[i * (intptr_t)bpp + (intptr_t)k] = c[k];
        }
    }
    return fresh;
}

#if !defined(__arm__)
/* 1 + 2^16 + 2^32, in a register: GCC makes a constant's product two shifts and two adds */
ALWAYS_INLINE uint64_t g565_gather(void)
{
    uint64_t gather = UINT64_C(0x100010001);
    __asm__("" : "+r"(gather));
    return gather;
}

/* The RGB565 word of a host's Gouraud channels as one 64-bit number (frame.h, rgb64_pack),
 * from one multiply: the channels' integer parts (bits 16-20, 37-42, 59-63) times
 * 1 + 2^16 + 2^32 land side by side in bits 48-63, r g b, and nothing else the product holds
 * reaches them (the copies lie at 16-20, 32-36 and 37-42, or past bit 63). Callgrind, the
 * sphere's Gouraud frame: 2,088,291 -> 1,813,122 instructions, a pixel 19 -> 11 untested and
 * 22 -> 15 tested; the frames byte for byte the same. A Cortex-M's 64-bit add and product
 * cost more than its three adds (gouraud_loop). */
ALWAYS_INLINE uint32_t g565_word(uint64_t c, uint64_t gather)
{
    const uint64_t ints = UINT64_C(0x1F) << 59 | UINT64_C(0x3F) << 37 | UINT64_C(0x1F) << 16;
    return (uint32_t)(((c & ints) * gather) >> 48);
}
#endif

/* Gouraud: I_p steps by the constant (I_b - I_a) / (x_b - x_a) per pixel. Depth and intensities
 * step in wrapping unsigned arithmetic: inside the span they stay in range, and the step past
 * the last pixel may leave it without anything being undefined. */
#if !defined(__arm__)
/* A host's Gouraud RGB565 span from the channels as one number c (rgb64_pack) stepped by dc. */
ALWAYS_INLINE uint32_t g565_loop(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z, uint32_t dz, uint64_t c, uint64_t dc,
                                 int tested)
{
    const uint64_t gather = g565_gather();
#if WIDE_STORES
    if (!tested && n >= PAIR_MIN) { /* two pixels a step, as flat_loop's */
        const uint64_t dc2 = 2 * dc;
        if (n & 1) {
            *zr++ = z, z += dz;
            store_565(px, (uint16_t)g565_word(c, gather)), px += 2;
            c += dc;
        }
        uint64_t zz = wide_pair(z, dz);
        const uint64_t dzz = wide_depth_step(dz);
        const size_t pairs = (uint32_t)n >> 1;
        px += pairs * 4, zr += pairs * 2;
        for (intptr_t i = -(intptr_t)pairs; i < 0; i++, zz += dzz, c += dc2) {
            memcpy(zr + 2 * i, &zz, 8);
            /* the first pixel's word in the high half: most significant byte first once swapped */
            const uint32_t w = __builtin_bswap32(g565_word(c, gather) << 16 | g565_word(c + dc, gather));
            memcpy(px + 4 * i, &w, 4);
        }
        return 0;
    }
#endif
    /* counted up from -n to 0 against the span's ends: one index for both rows and no compare
     * (an instruction a pixel less on x86) */
    uint32_t fresh = 0;
    px += (size_t)n * 2, zr += n;
    for (intptr_t i = -(intptr_t)n; i < 0; i++) {
        const uint32_t old = zr[i];
        if (!tested || z > old) {
            fresh += tested && old == 0;
            zr[i] = z;
            store_565(px + 2 * i, (uint16_t)g565_word(c, gather));
        }
        z += dz, c += dc;
    }
    return fresh; /* untested: 0, the caller counts the span's n */
}
#endif

ALWAYS_INLINE uint32_t gouraud_loop(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z, uint32_t dz, uint32_t r,
                                    uint32_t g, uint32_t b, uint32_t dr, uint32_t dg, uint32_t db,
                                    shade_format fmt, unsigned bpp, int tested)
{
    uint32_t fresh = 0; /* r, g, b carry half a step (frame.h, HALF_STEP) */
#if defined(__arm__)
    /* a pointer into each row, up to the depth row's end: the fewest registers (the M0 has
     * eight low ones) */
    for (const uint32_t *const end = zr + n; zr != end; zr++, px += bpp) {
        const uint32_t old = *zr;
        if (!tested || z > old) {
            fresh += tested && old == 0;
            *zr = z;
            if (fmt == SHADE_RGB565)
                put_565(px, r, g, b);
            else
                put_pixel(px, fmt, r, g, b);
        }
        z += dz, r += dr, g += dg, b += db;
    }
#else
    if (fmt == SHADE_RGB565) /* the three channels as one number */
        return g565_loop(px, zr, n, z, dz, rgb64_pack(r, g, b), rgb64_pack(dr, dg, db), tested);
    px += (size_t)n * bpp, zr += n;
    for (intptr_t i = -(intptr_t)n; i < 0; i++) {
        const uint32_t old = zr[i];
        if (!tested || z > old) {
            fresh += tested && old == 0;
            zr[i] = z;
            put_pixel(px + i * (intptr_t)bpp, fmt, r, g, b);
        }
        z += dz, r += dr, g += dg, b += db;
    }
#endif
    return fresh; /* untested: 0, the caller counts the span's n */
}

#if defined(__arm__)
/* Gouraud's RGB565 loops on a Cortex-M, out of line: inlined into the row they share the
 * registers with the walker, and GCC spills the steps they read every pixel (an M0's loop
 * took 25 instructions a pixel, on its own 18; an M3's walker spills less). A host's loop
 * stays inline, where its registers suffice and the call would only add. v: the depth and
 * the three intensities, then their steps (TRI_VALS), so the four arguments are registers. */
static __attribute__((noinline)) void g565_fresh(uint8_t *px, uint32_t *zr, int32_t n, const uint32_t *v)
{
    const uint32_t *d = v + TRI_VALS(3);
    (void)gouraud_loop(px, zr, n, v[0], d[0], v[1], v[2], v[3], d[1], d[2], d[3], SHADE_RGB565, 2, 0);
}
static __attribute__((noinline)) uint32_t g565_tested(uint8_t *px, uint32_t *zr, int32_t n, const uint32_t *v)
{
    const uint32_t *d = v + TRI_VALS(3);
    return gouraud_loop(px, zr, n, v[0], d[0], v[1], v[2], v[3], d[1], d[2], d[3], SHADE_RGB565, 2, 1);
}
#endif

ALWAYS_INLINE uint32_t phong_fast_loop(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z, uint32_t dz,
                                       const uint32_t a[6], const uint32_t da[6], const fast_lights *fl,
                                       unsigned count, int spec, shade_format fmt, unsigned bpp, int tested)
{
    uint32_t fresh = 0, ax = a[0], ay = a[1], az = a[2];
    const uint32_t dx = da[0], dy = da[1], dzn = da[2];
    for (int32_t i = 0; i < n; i++) {
        const uint32_t old = zr[i];
        if (!tested || z > old) {
            fresh += tested && old == 0;
            zr[i] = z;
            uint32_t rgb[3];
            /* q2_30 to q1_15 */
            const int32_t nz = shade_asr((int32_t)az, 15);
            phong_fast(fl, fl->dir, count, spec, shade_asr((int32_t)ax, 15), shade_asr((int32_t)ay, 15), nz, nz, rgb);
            put_pixel(px + (unsigned)i * bpp, fmt, rgb[0], rgb[1], rgb[2]);
        }
        z += dz, ax += dx, ay += dy, az += dzn;
    }
    return fresh;
}

/* The fast path's span, out of line: one light (the common case) gets its own loops, with and
 * without a specular term, unrolled so that the light's coefficients stay in registers. Inlined
 * into the row these nine loops would share one function with everything else, and the
 * register allocator serves them worse (measured: 5 instructions a pixel more). The pixel and
 * depth rows are restrict: nothing else this reads lives there. */
static __attribute__((noinline)) uint32_t phong_fast_span(uint8_t *restrict px, uint32_t *restrict zr, int32_t n,
                                                          uint32_t z, uint32_t dz, const uint32_t a[6],
                                                          const uint32_t da[6], const fast_lights *fl, int spec,
                                                          shade_format fmt)
{
#define PHONG_FAST_FORMATS(count, sp)                                                                        \
    switch (fmt) {                                                                                           \
    case SHADE_GRAY8: return phong_fast_loop(px, zr, n, z, dz, a, da, fl, count, sp, SHADE_GRAY8, 1, 1);     \
    case SHADE_RGB565: return phong_fast_loop(px, zr, n, z, dz, a, da, fl, count, sp, SHADE_RGB565, 2, 1);   \
    default: return phong_fast_loop(px, zr, n, z, dz, a, da, fl, count, sp, SHADE_RGB888, 3, 1);             \
    }
    if (fl->count == 1 && !spec)
        PHONG_FAST_FORMATS(1, 0)
    if (fl->count == 1)
        PHONG_FAST_FORMATS(1, 1)
    PHONG_FAST_FORMATS(fl->count, 1)
#undef PHONG_FAST_FORMATS
}

/* Phong: the normal steps like Gouraud's intensity, is renormalised, and lit, per pixel. The
 * eye position steps along too only when a point light or a local viewer needs it, and then
 * the general illumination model runs. */
/* The fast path's lights copied into the walker's locals when the object changes (once a row
 * for one object): read through the frame, every pixel store could change them for all the
 * compiler knows, and it would reload them per pixel. */
typedef struct light_cache {
    int object; /* whose lights fl holds, or -1 */
    int spec;   /* any of them has a specular term */
    fast_lights fl;
} light_cache;

/* One pixel of the general model: the normal n (q2_30) to q16_16, unit length by the
 * reciprocal root of |n|^2, and lit at eye point p (q16_16). */
ALWAYS_INLINE void phong_pixel(uint8_t *px, shade_format fmt, const objstate *o, uint32_t ax, uint32_t ay, uint32_t az,
                               uint32_t px3, uint32_t py3, uint32_t pz3)
{
    const int32_t nx = shade_asr((int32_t)ax + 8192, 14), ny = shade_asr((int32_t)ay + 8192, 14),
                  nz = shade_asr((int32_t)az + 8192, 14);
    const uint64_t len2 = (uint64_t)((int64_t)nx * nx + (int64_t)ny * ny + (int64_t)nz * nz);
    /* |n| <= 1, so len2 / 16 fits q4_28; a normal under a quarter long (where two far apart
     * meet) takes all of len2's bits, read as q4_28 16 |n|^2 so the root's reciprocal a
     * quarter: len2 / 16 would drop the low ones, all that a few units in the last place
     * have (and N.L would come out past 1) */
    const int small = len2 < (1u << 28);
    const int64_t k = (int64_t)shade_rsqrt_q28(small ? (uint32_t)len2 : (uint32_t)(len2 >> 4)) << (small ? 2 : 0);
    const shade_vec3 nn = {(int32_t)shade_round_shift(nx * k, 16), (int32_t)shade_round_shift(ny * k, 16),
                           (int32_t)shade_round_shift(nz * k, 16)};
    const shade_vec3 p = {(int32_t)px3, (int32_t)py3, (int32_t)pz3};
    int32_t rgb[3];
    shade_illuminate(&o->light, nn, p, rgb);
    put_pixel(px, fmt, (uint32_t)rgb[0] + 32768u, (uint32_t)rgb[1] + 32768u, (uint32_t)rgb[2] + 32768u);
}

ALWAYS_INLINE uint32_t phong_loop(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z, uint32_t dz, const uint32_t a[6],
                                  const uint32_t da[6], const objstate *o, int object, light_cache *lc,
                                  shade_format fmt, unsigned bpp)
{
    uint32_t fresh = 0, ax = a[0], ay = a[1], az = a[2];
    const uint32_t dx = da[0], dy = da[1], dzn = da[2];
    const uint32_t *end = zr + n;
    if (o->phong_fast) {
        if (lc->object != object) { /* the object's lights, prepared once a frame (vertex.c) */
            lc->fl = o->fl;
            lc->spec = o->fl_spec;
            lc->object = object;
        }
        (void)bpp;
        return phong_fast_span(px, zr, n, z, dz, a, da, &lc->fl, lc->spec, fmt);
    }
    uint32_t px3 = a[3], py3 = a[4], pz3 = a[5];
    const uint32_t dpx = da[3], dpy = da[4], dpz = da[5];
    for (; zr < end; zr++, px += bpp) {
        const uint32_t old = *zr;
        if (z > old) {
            fresh += old == 0;
            *zr = z;
            phong_pixel(px, fmt, o, ax, ay, az, px3, py3, pz3);
        }
        z += dz, ax += dx, ay += dy, az += dzn;
        px3 += dpx, py3 += dpy, pz3 += dpz;
    }
    return fresh;
}

/* Keeps a stepped value inside [lo, hi] at both ends of the span, so no pixel between can
 * leave it either (rounding can push an end a few units out; a sliver whose gradients were
 * cut to range, far more). */
static void keep_between(uint32_t *a, uint32_t *da, int32_t n, int32_t lo, int32_t hi)
{
    const int64_t a0s = (int32_t)*a, end = a0s + (int64_t)(int32_t)*da * (n - 1);
    if (a0s >= lo && a0s <= hi && end >= lo && end <= hi)
        return;
    const int64_t a0 = a0s < lo ? lo : a0s > hi ? hi : a0s;
    const int64_t a1 = end < lo ? lo : end > hi ? hi : end;
    *a = (uint32_t)a0;
    *da = n > 1 ? (uint32_t)(int32_t)((a1 - a0) / (n - 1)) : 0; /* rare: only when an end strayed */
}

/* Whether a Gouraud span's intensities lie in [0, full scale] at both its ends (v: fill's
 * form, with half a step added), so that keep_between would leave them as they are: most
 * spans of a triangle near either end of the scale, which then take the common loop. */
ALWAYS_INLINE int ends_in_range(const uint32_t *v, int32_t n, shade_format fmt)
{
    const unsigned nv = TRI_VALS(3);
    int in = 1;
    for (unsigned k = 0; k < 3; k++) {
        const uint32_t max = (fmt == SHADE_RGB565 ? (k == 1 ? 63u : 31u) : 255u) * SHADE_ONE_Q16; /* chan_max */
        const int32_t a = (int32_t)(v[1 + k] - HALF_STEP);
        const int64_t end = a + (int64_t)(int32_t)v[nv + 1 + k] * (n - 1);
        in &= (uint32_t)a <= max && (uint64_t)end <= max;
    }
    return in;
}

/* One span of the scene's mode in format fmt: v[] holds the depth and the mode's values at
 * its first pixel, then their steps (frame.h, TRI_VALS). A span right of everything this row
 * has drawn so far takes its mode's untested loop. Only that end is kept: the spans come left
 * to right (active.c sorts them so), and the few that land left of what is drawn take the
 * test. A hull's left end too cost a compare and a move every span, and let those few go
 * untested; the row is then cleared from pixel 0 to the right end, a few words more
 * (callgrind, the sphere: Gouraud 1,637,184 -> 1,587,623 instructions a frame, flat
 * 1,166,060 -> 1,128,274, the teapot's 5,047,197 -> 4,944,446). */
ALWAYS_INLINE void fill_body(frame *f, rowacc *acc, light_cache *lc, const rec_head *h, int32_t x, int32_t n,
                             const uint32_t *v, int fresh_row, int clamp, shade_shading mode, shade_format fmt,
                             unsigned bpp)
{
    const unsigned nv = TRI_VALS(shade__attrs_for(mode));
    const uint32_t z = v[0], dz = v[nv], *a = v + 1, *da = v + nv + 1;
    uint8_t *px = f->row + (size_t)x * bpp;
    uint32_t *zr = f->zrow + x;
    if (mode == SHADE_FLAT) {
        if (fresh_row) {
            (void)flat_loop(px, zr, n, z, dz, h->flat_px, fmt, bpp, 0);
            acc->untested += (uint32_t)n;
        } else {
            acc->tested += (uint32_t)n;
            acc->tfresh += flat_loop(px, zr, n, z, dz, h->flat_px, fmt, bpp, 1);
        }
    } else if (mode == SHADE_GOURAUD) {
        uint32_t c[2 * TRI_VALS(3)];
        if (clamp) { /* on copies: v may be the record's own values */
            uint32_t *const ca = c + 1, *const cd = c + nv + 1;
            c[0] = z, c[nv] = dz;
            for (unsigned k = 0; k < 3; k++) {
                ca[k] = a[k] - HALF_STEP, cd[k] = da[k];
                keep_between(&ca[k], &cd[k], n, 0, f->chan_max[k]);
                ca[k] += HALF_STEP;
            }
            v = c, a = ca, da = cd;
        }
        if (fresh_row) {
#if defined(__arm__)
            if (fmt == SHADE_RGB565)
                g565_fresh(px, zr, n, v);
            else
#endif
            (void)gouraud_loop(px, zr, n, z, dz, a[0], a[1], a[2], da[0], da[1], da[2], fmt, bpp, 0);
            acc->untested += (uint32_t)n;
        } else {
            acc->tested += (uint32_t)n;
#if defined(__arm__)
            if (fmt == SHADE_RGB565)
                acc->tfresh += g565_tested(px, zr, n, v);
            else
#endif
            acc->tfresh += gouraud_loop(px, zr, n, z, dz, a[0], a[1], a[2], da[0], da[1], da[2], fmt, bpp, 1);
        }
    } else { /* the test costs little here */
        uint32_t c[2 * TRI_VALS(6)];
        if (h->clamp) { /* a sliver's gradients cut to range: its normal's components back
                           inside [-1, 1] (q2_30), where phong_fast's products fit */
            memcpy(c, v, sizeof c);
            for (unsigned k = 1; k <= 3; k++)
                keep_between(&c[k], &c[nv + k], n, -(1 << 30), 1 << 30);
            a = c + 1, da = c + nv + 1;
        }
        acc->tested += (uint32_t)n;
        acc->tfresh += phong_loop(px, zr, n, z, dz, a, da, &f->obj[h->object], h->object, lc, fmt, bpp);
    }
}

/* A flat or Gouraud span that needs the depth test or the clamp, out of line: inlined, these
 * loops would share the walker's registers with the common untested span's and push its
 * values onto the stack. */
static __attribute__((noinline)) void fill_rare(frame *f, rowacc *acc, const rec_head *h, int32_t x, int32_t n,
                                                const uint32_t *v, int fresh_row)
{
#define FILL_FORMATS(mode)                                                                               \
    switch (f->format) {                                                                                 \
    case SHADE_GRAY8: fill_body(f, acc, NULL, h, x, n, v, fresh_row, h->clamp, mode, SHADE_GRAY8, 1); break;   \
    case SHADE_RGB565: fill_body(f, acc, NULL, h, x, n, v, fresh_row, h->clamp, mode, SHADE_RGB565, 2); break; \
    default: fill_body(f, acc, NULL, h, x, n, v, fresh_row, h->clamp, mode, SHADE_RGB888, 3); break;           \
    }
    if (f->s->shading == SHADE_FLAT)
        FILL_FORMATS(SHADE_FLAT)
    else
        FILL_FORMATS(SHADE_GOURAUD)
#undef FILL_FORMATS
}

/* A span of n pixels from x into the row's right end and counters: whether it lies right of
 * everything drawn so far, so needs no depth test. */
ALWAYS_INLINE int span_start(rowacc *acc, int32_t x, int32_t n)
{
    const int fresh_row = x >= acc->hi;
    acc->hi = x + n > acc->hi ? x + n : acc->hi;
    acc->spans++;
    return fresh_row;
}

ALWAYS_INLINE void fill(frame *f, rowacc *acc, light_cache *lc, const rec_head *h, int32_t x, int32_t n,
                        const uint32_t *v, shade_shading mode, shade_format fmt, unsigned bpp)
{
    const int fresh_row = span_start(acc, x, n);
    if (mode != SHADE_PHONG && (!fresh_row || (mode == SHADE_GOURAUD && h->clamp && !ends_in_range(v, n, fmt))))
        fill_rare(f, acc, h, x, n, v, fresh_row);
    else
        fill_body(f, acc, lc, h, x, n, v, fresh_row, 0, mode, fmt, bpp);
}

/* ---- triangles -------------------------------------------------------------------------- */

#if TRI_RGB64
/* A triangle's span from its channels as one number (frame.h, TRI_RGB64): fill's work for it,
 * the untested loop inline and the tested one out of line. */
static __attribute__((noinline)) uint32_t g565_tested64(uint8_t *px, uint32_t *zr, int32_t n, uint32_t z,
                                                        uint32_t dz, uint64_t c, uint64_t dc)
{
    return g565_loop(px, zr, n, z, dz, c, dc, 1);
}

ALWAYS_INLINE void fill_rgb64(frame *f, rowacc *acc, int32_t x, int32_t n, uint32_t z, uint32_t dz, uint64_t c,
                              uint64_t dc)
{
    uint8_t *px = f->row + (size_t)x * 2;
    uint32_t *zr = f->zrow + x;
    if (span_start(acc, x, n)) {
        (void)g565_loop(px, zr, n, z, dz, c, dc, 0);
        acc->untested += (uint32_t)n;
    } else {
        acc->tested += (uint32_t)n;
        acc->tfresh += g565_tested64(px, zr, n, z, dz, c, dc);
    }
}
#endif

/* One row of a triangle with na attributes: the span between its edges from the values where
 * they stand (read straight from the record, so that nothing is held across the pixel loop),
 * then the step down, and at its event row the switch to the lower short edge or, after its
 * last row, 1: retire it. rgb64: its channels are one number (TRI_RGB64); plain: its h.plain,
 * so that no span is cut. */
ALWAYS_INLINE int tri_row(frame *f, rowacc *acc, light_cache *lc, tri_rec *t, int32_t y, unsigned na, shade_shading mode,
                          shade_format fmt, unsigned bpp, int rgb64, int plain)
{
    const int32_t first = t->left.p, end = t->right.p;
    const int32_t x1 = end > f->w ? f->w : end;
    const unsigned nv = TRI_VALS(na);
    uint32_t *v = t->v;
    const uint32_t *gx = v + nv;
    const uint32_t *inc = v + 2 * nv;
    pdda *l = &t->left;
    if (rgb64) {
#if TRI_RGB64
        /* the same as below with depth and the one number (frame.h) */
        const uint64_t c = rgb64_get(v + 1), dc = rgb64_get(gx + 1);
        if (plain) {
            if (first < end)
                fill_rgb64(f, acc, first, end - first, v[0], gx[0], c, dc);
        } else if (first >= 0 && first < x1) {
            fill_rgb64(f, acc, first, x1 - first, v[0], gx[0], c, dc);
        } else if (first < x1 && x1 > 0) {
            const uint32_t in = (uint32_t)-first;
            fill_rgb64(f, acc, 0, x1, v[0] + gx[0] * in, gx[0], c + dc * in, dc);
        }
        if (pdda_step(l)) {
            v[0] += inc[0] + gx[0];
            rgb64_put(v + 1, c + rgb64_get(inc + 1) + dc);
        } else {
            v[0] += inc[0];
            rgb64_put(v + 1, c + rgb64_get(inc + 1));
        }
#endif
    } else {
        if (plain) {
            if (first < end)
                fill(f, acc, lc, &t->h, first, end - first, v, mode, fmt, bpp);
        } else if (first >= 0 && first < x1) {
            fill(f, acc, lc, &t->h, first, x1 - first, v, mode, fmt, bpp);
        } else if (first < x1 && x1 > 0) { /* cut off at the frame's left: the values at pixel 0 */
            const uint32_t in = (uint32_t)-first;
            uint32_t c[2 * TRI_VALS(MAX_ATTRS)];
            UNROLL for (unsigned k = 0; k < nv; k++)
                c[k] = v[k] + gx[k] * in, c[nv + k] = gx[k];
            fill(f, acc, lc, &t->h, 0, x1, c, mode, fmt, bpp);
        }
        /* down a row: the left edge moves by its floor step, or one pixel more, the values with it */
        if (pdda_step(l)) {
            UNROLL for (unsigned k = 0; k < nv; k++)
                v[k] += inc[k] + gx[k];
        } else {
            UNROLL for (unsigned k = 0; k < nv; k++)
                v[k] += inc[k];
        }
    }
    (void)pdda_step(&t->right);
    if (--t->event_rows != 0)
        return 0;
    if (y == t->h.y_last)
        return 1; /* done: retire it */
    shade__tri_switch(f, t, y + 1); /* past the middle vertex: the short side goes on along v1 -> v2 */
    t->event_rows = (int16_t)(t->h.y_last - y);
    return 0;
}

/* ---- tiny triangles ----------------------------------------------------------------------- */

/* Phong's tiny pixel, out of line: its registers would otherwise be saved and restored for
 * every flat or Gouraud one too (the teapot's Gouraud frame 0.4 % more; its Phong frame
 * takes 0.3 % more for the call). */
static __attribute__((noinline)) void tiny_phong(const frame *f, const rec_head *h, const int32_t *a, uint8_t px[4])
{
    const shade_format fmt = f->format;
    const objstate *o = &f->obj[h->object];
    if (o->phong_fast) {
        uint32_t rgb[3];
        const int32_t nz = shade_asr(a[2], 15);
        phong_fast(&o->fl, o->fl.dir, o->fl.count, o->fl_spec, shade_asr(a[0], 15), shade_asr(a[1], 15), nz, nz, rgb);
        put_pixel(px, fmt, rgb[0], rgb[1], rgb[2]);
    } else {
        phong_pixel(px, fmt, o, (uint32_t)a[0], (uint32_t)a[1], (uint32_t)a[2], (uint32_t)a[3], (uint32_t)a[4],
                    (uint32_t)a[5]);
    }
}

/* A tiny triangle's pixel (frame.h, tiny_rec) from its values at the pixel's centre, as the
 * mode's span loop would shade it there, into out's first bpp bytes. */
void shade__tiny_shade(const frame *f, const rec_head *h, const int32_t *a, uint8_t out[3])
{
    _Alignas(4) uint8_t px[4]; /* the pixel stores are aligned ones (frame.h) */
    const shade_format fmt = f->format;
    if (f->s->shading == SHADE_FLAT) {
        memcpy(px, h->flat_px, 3);
    } else if (f->s->shading == SHADE_GOURAUD) {
        if (fmt == SHADE_RGB565) { /* most significant byte first, as store_565 */
            const uint32_t w = shade__tiny_word565(f, a);
            out[0] = (uint8_t)(w >> 8), out[1] = (uint8_t)w;
            return;
        }
        uint32_t c[3];
        shade__tiny_channels(f, a, c);
        put_pixel(px, fmt, c[0], c[1], c[2]);
    } else {
        tiny_phong(f, h, a, px);
    }
    memcpy(out, px, 3);
}

/* A tiny triangle's pixels on row y: a depth test and a store each. */
ALWAYS_INLINE void tiny_row(rowacc *acc, uint8_t *row, uint32_t *zrow, tiny_rec *t, int32_t y, unsigned bpp)
{
    const uint32_t dy = (uint32_t)(y - t->top);
    unsigned k = t->at;
    if (k >= t->n || t->dy[k] != dy)
        return; /* no centre of this row is covered */
    const int32_t lo = t->x[k];
    for (; k < t->n && t->dy[k] == dy; k++)
        acc->tfresh += shade__tiny_put(row, zrow, bpp, t->x[k], t->z[k], t->px[k]);
    const int32_t hi = t->x[k - 1] + 1;
    acc->hi = hi > acc->hi ? hi : acc->hi;
    acc->tested += (uint32_t)(hi - lo);
    acc->spans++;
    t->at = (uint8_t)k;
}

/* ---- n-gons ----------------------------------------------------------------------------- */

/* The span between two crossings of an n-gon: per-pixel steps from one reciprocal of its
 * width, I_p = I_a + (I_b - I_a) (x_p - x_a) / (x_b - x_a) stepped. Specialised like the
 * triangle's row: na, mode and fmt are constants where it is inlined. */
ALWAYS_INLINE void ngon_span_body(frame *f, rowacc *acc, const ngon_rec *g, const nedge_rec *l, const nedge_rec *r, unsigned na,
                                  shade_shading mode)
{
    int32_t x0 = dda_pixel(&l->x), x1 = dda_pixel(&r->x);
    x0 = x0 < 0 ? 0 : x0;
    x1 = x1 > f->w ? f->w : x1;
    if (x0 >= x1)
        return;
    /* crossings lie within the guard band, so the width and the offset fit 32 bits, and
     * every product below is 32 x 32 bits but depth's (one instruction on a Cortex-M3, where
     * a 64 x 64 one is three and more) */
    int32_t w_q16 = r->x_q16 - l->x_q16;
    int32_t off_q16 = x0 * SHADE_ONE_Q16 + SHADE_ONE_Q16 / 2 - l->x_q16;
    w_q16 = w_q16 < 0 ? 0 : w_q16;
    off_q16 = off_q16 < 0 ? 0 : off_q16 > w_q16 ? w_q16 : off_q16;
    const int64_t zl = l->z, zr = r->z;
    uint32_t vals[2 * TRI_VALS(MAX_ATTRS)]; /* fill's form: depth and values, then their steps */
    const unsigned nv = TRI_VALS(na);
    uint32_t *const a = vals + 1, *const da = vals + nv + 1;
    uint32_t z, dz;
    if (w_q16 >= SHADE_ONE_Q16) {
        const int32_t recip = (int32_t)step_span_recip(w_q16); /* at most 2^30 */
        const int64_t dz64 = shade_round_shift(recip_smul64(zr - zl, recip), 30); /* |dz| < 2^32 */
        dz = (uint32_t)dz64;
        z = (uint32_t)(zl + shade_asr64(recip_smul64(dz64, off_q16), 16));
        UNROLL for (unsigned k = 0; k < na; k++) {
            if (mode == SHADE_GOURAUD) {
                /* intensities lie in [0, 2^24), so the step and the start fit 32 bits as they
                 * are (the step is at most the ends' difference, the start between the ends
                 * but for its rounding): step_span_* without the saturation */
                const int32_t d = (int32_t)shade_round_shift(recip_smul(r->attr[k] - l->attr[k], recip), 30);
                da[k] = (uint32_t)d;
                a[k] = (uint32_t)(l->attr[k] + (int32_t)shade_asr64(recip_smul(d, off_q16), 16));
            } else { /* a normal's components may cross from -1 to 1 */
                const int32_t d = step_span_delta(l->attr[k], r->attr[k], recip);
                da[k] = (uint32_t)d;
                a[k] = (uint32_t)step_span_start(l->attr[k], d, off_q16);
            }
        }
    } else {
        /* narrower than a pixel: at most one pixel, at t = off / w along the span */
        const int64_t t_q16 = w_q16 > 0 ? ((int64_t)off_q16 * SHADE_ONE_Q16) / w_q16 : 0;
        dz = 0;
        z = (uint32_t)(zl + shade_asr64((zr - zl) * t_q16, 16));
        UNROLL for (unsigned k = 0; k < na; k++) {
            da[k] = 0;
            a[k] = (uint32_t)(l->attr[k] + shade_asr64(((int64_t)r->attr[k] - l->attr[k]) * t_q16, 16));
        }
    }
    if (mode == SHADE_GOURAUD) /* what the span loop takes (frame.h) */
        UNROLL for (unsigned k = 0; k < na; k++)
            a[k] += HALF_STEP;
    vals[0] = z, vals[nv] = dz;
    light_cache lc;
    lc.object = -1;
    switch (f->format) { /* n-gons are the rarer path: the format is looked up per span */
    case SHADE_GRAY8: fill(f, acc, &lc, &g->h, x0, x1 - x0, vals, mode, SHADE_GRAY8, 1); break;
    case SHADE_RGB565: fill(f, acc, &lc, &g->h, x0, x1 - x0, vals, mode, SHADE_RGB565, 2); break;
    default: fill(f, acc, &lc, &g->h, x0, x1 - x0, vals, mode, SHADE_RGB888, 3); break;
    }
}

/* Out of line, one per mode: the n-gon rows call it from several places, and each inlined copy
 * would repeat the mode's loops for every format (and, with GCC, the stack frame). */
#define NOINLINE static __attribute__((noinline))
NOINLINE void ngon_span_flat(frame *f, rowacc *acc, const ngon_rec *g, const nedge_rec *l, const nedge_rec *r)
{
    ngon_span_body(f, acc, g, l, r, 0, SHADE_FLAT);
}
NOINLINE void ngon_span_gouraud(frame *f, rowacc *acc, const ngon_rec *g, const nedge_rec *l, const nedge_rec *r)
{
    ngon_span_body(f, acc, g, l, r, 3, SHADE_GOURAUD);
}
NOINLINE void ngon_span_phong(frame *f, rowacc *acc, const ngon_rec *g, const nedge_rec *l, const nedge_rec *r)
{
    ngon_span_body(f, acc, g, l, r, 6, SHADE_PHONG);
}

ALWAYS_INLINE void ngon_span(frame *f, rowacc *acc, const ngon_rec *g, const nedge_rec *l, const nedge_rec *r,
                             shade_shading mode)
{
    (mode == SHADE_FLAT ? ngon_span_flat : mode == SHADE_GOURAUD ? ngon_span_gouraud : ngon_span_phong)(f, acc, g, l, r);
}

/* Where a crossing sorts: its exact x, the floor and whether a fraction follows. */
static int64_t cross_key(const nedge_rec *e)
{
    return (int64_t)e->x.xq * 2 + (e->x.rem != 0);
}

/* Whether crossing a lies left of b, cross_key's order in 32 bits. */
ALWAYS_INLINE int cross_before(const nedge_rec *a, const nedge_rec *b)
{
    return a->x.xq != b->x.xq ? a->x.xq < b->x.xq : a->x.rem == 0 && b->x.rem != 0;
}

/* Record i of the pool, by the mode's constant record size (work.c), as the walker finds
 * them: rec_at's through the frame would reload the pool and the size. */
ALWAYS_INLINE void *rec_in(uint8_t *pool, shade_shading mode, uint16_t i)
{
    return pool + shade__rec_stride(mode) * i;
}

/* The textbook's constant-step update down an edge: I' = I + dI. */
ALWAYS_INLINE void edge_step(nedge_rec *e, unsigned na)
{
    dda_step(&e->x);
    e->x_q16 = step_add(e->x_q16, e->dx_q16);
    e->z += e->dz;
    UNROLL for (unsigned k = 0; k < na; k++)
        e->attr[k] = step_add(e->attr[k], e->attr[na + k]);
}

/* A monotone n-gon's row: its two crossings are the first two edges, one span, and an edge
 * that ends on this row leaves the list at once. Every row of a monotone n-gon crosses exactly
 * two of its edges, one down each side; the list is in the order of their first rows, and the
 * finished ones have left it, so those two come first: no search, no test (setup.c, and
 * tests/test_stages.c holds set-up to it). */
ALWAYS_INLINE void ngon_row_monotone(frame *f, rowacc *acc, ngon_rec *g, int32_t y, unsigned na, shade_shading mode)
{
    uint8_t *const pool = f->pool;
    nedge_rec *a = rec_in(pool, mode, g->edges);
    nedge_rec *b = rec_in(pool, mode, a->h.next);
    const int swap = cross_before(b, a);
    if (mode == SHADE_GOURAUD) /* its one span inline (an385 -0.5 instructions a pixel; flat's
                                  and Phong's rows measured better with the call) */
        ngon_span_body(f, acc, g, swap ? b : a, swap ? a : b, na, mode);
    else
        ngon_span(f, acc, g, swap ? b : a, swap ? a : b, mode);
    edge_step(a, na);
    edge_step(b, na);
    if (a->h.y_last != y && b->h.y_last != y)
        return; /* most rows: both go on */
    uint16_t *link = &g->edges;
    for (unsigned k = 0; k < 2 && *link != NIL; k++) {
        const uint16_t i = *link;
        rec_head *e = rec_in(pool, mode, i);
        if (e->y_last == y)
            rec_unlink(f, link, e, i);
        else
            link = &e->next;
    }
}

/* The general row: the crossings sorted, paired by the even-odd rule, every live edge stepped. */
ALWAYS_INLINE void ngon_row_general(frame *f, rowacc *acc, ngon_rec *g, int32_t y, unsigned na, shade_shading mode)
{
    const nedge_rec *cross[CLIP_VERTS];
    unsigned nc = 0;
    for (uint16_t i = g->edges; i != NIL;) {
        nedge_rec *e = rec_in(f->pool, mode, i);
        i = e->h.next;
        if (e->y_first > y || e->h.y_last < y)
            continue;
        unsigned k = nc++; /* insertion sort by x */
        while (k > 0 && cross_key(cross[k - 1]) > cross_key(e)) {
            cross[k] = cross[k - 1];
            k--;
        }
        cross[k] = e;
    }
    for (unsigned k = 0; k + 1 < nc; k += 2) /* even-odd pairs */
        ngon_span(f, acc, g, cross[k], cross[k + 1], mode);
    for (uint16_t i = g->edges; i != NIL;) {
        nedge_rec *e = rec_in(f->pool, mode, i);
        i = e->h.next;
        if (e->y_first <= y)
            edge_step(e, na);
    }
}

/* One general row function per mode, out of line: the rarer path, with its crossings' array. */
NOINLINE void ngon_general_flat(frame *f, rowacc *acc, ngon_rec *g, int32_t y) { ngon_row_general(f, acc, g, y, 0, SHADE_FLAT); }
NOINLINE void ngon_general_gouraud(frame *f, rowacc *acc, ngon_rec *g, int32_t y) { ngon_row_general(f, acc, g, y, 3, SHADE_GOURAUD); }
NOINLINE void ngon_general_phong(frame *f, rowacc *acc, ngon_rec *g, int32_t y) { ngon_row_general(f, acc, g, y, 6, SHADE_PHONG); }

/* The n-gons' list on one row (active.c keeps it apart from the triangles'), each n-gon's row
 * and its retirement after its last. */
ALWAYS_INLINE void ngon_list(frame *f, rowacc *acc, int32_t y, unsigned na, shade_shading mode)
{
    uint16_t *link = &f->head_ngon; /* as the triangles' (walk) */
    for (uint16_t i = *link; i != NIL; i = *link) {
        ngon_rec *g = rec_in(f->pool, mode, i);
        if (g->monotone)
            ngon_row_monotone(f, acc, g, y, na, mode);
        else
            (mode == SHADE_FLAT ? ngon_general_flat : mode == SHADE_GOURAUD ? ngon_general_gouraud : ngon_general_phong)(f, acc, g, y);
        if (g->h.y_last == y)
            shade__retire_ngon(f, link, i);
        else
            link = &g->h.next;
    }
}

/* One per mode, out of line: inlined, its rows would share the walker's registers with the
 * triangles' (and each format's walker would repeat it). */
NOINLINE void ngon_list_flat(frame *f, rowacc *acc, int32_t y) { ngon_list(f, acc, y, 0, SHADE_FLAT); }
NOINLINE void ngon_list_gouraud(frame *f, rowacc *acc, int32_t y) { ngon_list(f, acc, y, 3, SHADE_GOURAUD); }
NOINLINE void ngon_list_phong(frame *f, rowacc *acc, int32_t y) { ngon_list(f, acc, y, 6, SHADE_PHONG); }

/* The tiny triangles' list on one row, out of line (a big mesh's pixel or two each), one loop
 * per pixel size. */
ALWAYS_INLINE void tiny_list_bpp(frame *f, rowacc *acc, int32_t y, unsigned bpp)
{
    uint16_t *link = &f->head_tiny; /* as the triangles' (walk) */
    for (uint16_t i = *link; i != NIL; i = *link) {
        tiny_rec *t = rec_at(f, i);
        tiny_row(acc, f->row, f->zrow, t, y, bpp);
        if (t->h.y_last == y)
            rec_unlink(f, link, &t->h, i);
        else
            link = &t->h.next;
    }
}

static __attribute__((noinline)) void tiny_list(frame *f, rowacc *acc, int32_t y)
{
    switch (f->bpp) {
    case 1: tiny_list_bpp(f, acc, y, 1); break;
    case 2: tiny_list_bpp(f, acc, y, 2); break;
    default: tiny_list_bpp(f, acc, y, 3); break;
    }
}

/* ---- the row ---------------------------------------------------------------------------- */

ALWAYS_INLINE void walk(frame *f, int32_t y, unsigned na, shade_shading mode, shade_format fmt, unsigned bpp)
{
    rowacc acc = {f->touch_hi, 0, 0, 0, 0};
    uint8_t *const pool = f->pool; /* the records lie a constant apart (work.c sets f->rec_stride so) */
    light_cache lc;
    lc.object = -1;
    /* the triangles, the tiny ones, then the n-gons: three lists (active.c); link is the
     * place that holds the next record's number, so that a finished one leaves by one store */
    uint16_t *link = &f->head_rec;
    for (uint16_t i = *link; i != NIL;) {
        tri_rec *t = rec_in(pool, mode, i);
        int done; /* its last row: retire it */
        const int rgb64 = TRI_RGB64 && mode == SHADE_GOURAUD && fmt == SHADE_RGB565;
        /* most: no cut, no clamp (Phong's third copy of the row measured worse: its specular
         * frame +2 %, the registers its loops need) */
        if (mode != SHADE_PHONG && t->h.plain)
            done = tri_row(f, &acc, &lc, t, y, na, mode, fmt, bpp, rgb64, 1);
        else if (rgb64 && !t->h.clamp)
            done = tri_row(f, &acc, &lc, t, y, na, mode, fmt, bpp, 1, 0);
        else
            done = tri_row(f, &acc, &lc, t, y, na, mode, fmt, bpp, 0, 0);
        const uint16_t next = t->h.next;
        if (done)
            rec_unlink(f, link, (rec_head *)t, i);
        else
            link = &t->h.next;
        i = next;
    }
    if (f->head_tiny != NIL) /* depth-tested anyway: after the triangles, whose spans they
                                would push into the tested loops */
        tiny_list(f, &acc, y);
    if (f->head_ngon != NIL)
        (mode == SHADE_FLAT ? ngon_list_flat : mode == SHADE_GOURAUD ? ngon_list_gouraud : ngon_list_phong)(f, &acc, y);
    f->touch_hi = acc.hi;
    f->st.spans += acc.spans;
    f->st.span_pixels += acc.untested + acc.tested;
    f->st.pixels_covered += acc.untested + acc.tfresh;
}

/* One walker per mode and format, so that every span loop is specialised and inlined. */
#define WALK(na, mode)                                                                            \
    switch (f->format) {                                                                          \
    case SHADE_GRAY8: walk(f, y, na, mode, SHADE_GRAY8, 1); break;                                \
    case SHADE_RGB565: walk(f, y, na, mode, SHADE_RGB565, 2); break;                              \
    default: walk(f, y, na, mode, SHADE_RGB888, 3); break;                                        \
    }

void shade__draw_row(frame *f, int32_t y)
{
    switch (f->s->shading) {
    case SHADE_FLAT: WALK(0, SHADE_FLAT) break;
    case SHADE_GOURAUD: WALK(3, SHADE_GOURAUD) break;
    default: WALK(6, SHADE_PHONG) break;
    }
}
