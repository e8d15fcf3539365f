/* setup.c - polygon set-up, once per polygon when its top row comes: a triangle's edges and
 * planes, a tiny triangle's pixels, an n-gon's edges, a flat polygon's colour. Every division
 * the raster needs is here: two 32-bit ones per triangle edge for its exact x step, one
 * reciprocal (recip.h) per triangle or n-gon edge that all its values' gradients or steps
 * multiply by, and two 32-bit ones per pixel of a tiny triangle for its weights. */
#include "frame.h"
#include "illum.h"
#include "recip.h"
#include "step.h"

/* floor(n / d) and the remainder in [0, d), for d > 0 */
static void floor_div64(int64_t n, int64_t d, int64_t *q, int64_t *r)
{
    int64_t a = n / d, b = n % d;
    if (b < 0) {
        a--;
        b += d;
    }
    *q = a;
    *r = b;
}

static void floor_div32(int32_t n, int32_t d, int32_t *q, int32_t *r)
{
    int32_t a = n / d, b = n % d;
    if (b < 0) {
        a--;
        b += d;
    }
    *q = a;
    *r = b;
}

/* The edge from (xa, ya) down to (xb, yb) (ya < yb, q28_4) where it crosses row `row`'s centre
 * line (row >= first_row(ya)): x = xa + (xb - xa) (16 row + 8 - ya) / (yb - ya), exactly. */
void shade__dda_init(dda *d, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int32_t row)
{
    const int32_t dx = xb - xa, dy = yb - ya, off = 16 * row + 8 - ya;
    /* screen coordinates stay within 2^19 of each other, so 16 dx fits easily */
    int32_t q, r;
    floor_div32(16 * dx, dy, &q, &r);
    d->step = q;
    d->rstep = (uint32_t)r;
    d->dy = (uint32_t)dy;
    if (off < 16) { /* the usual case, the top vertex just above the row: 32 bits suffice */
        floor_div32(dx * off, dy, &q, &r);
        d->xq = xa + q;
        d->rem = (uint32_t)r;
    } else { /* the edge starts above the frame */
        int64_t q64, r64;
        floor_div64((int64_t)dx * off, dy, &q64, &r64);
        d->xq = (int32_t)(xa + q64);
        d->rem = (uint32_t)r64;
    }
}

/* The same edge in pixels (frame.h, pdda). With xa - 8 = 16 qa + ra, N = qa den + ra dy + dx off,
 * so p = qa + floor((ra dy + dx off + den - 1) / den): 32 bits while off < 16. */
/* Inline in a host's triangle set-up (x86 sphere -0.9 %, teapot -0.9 %); a Cortex-M keeps the
 * call, where the three inline copies per mode cost 4 KB of flash for 0.1 instructions a
 * covered pixel. */
#if defined(__arm__)
#define TRI_PDDA_INIT shade__pdda_init
#else
#define TRI_PDDA_INIT pdda_init
#endif
static inline __attribute__((always_inline)) void pdda_init(pdda *d, int32_t xa, int32_t ya, int32_t xb, int32_t yb,
                                                            int32_t row)
{
    const int32_t dx = xb - xa, dy = yb - ya, off = 16 * row + 8 - ya, den = 16 * dy;
    const int32_t qa = shade_asr(xa - 8, 4), ra = (xa - 8) & 15;
    int32_t q, r;
    floor_div32(16 * dx, den, &q, &r);
    d->step = q;
    d->estep = (uint32_t)r;
    d->bias = 0u - (uint32_t)den;
    if (off < 16) { /* ra dy < 2^22 and |dx off| < 2^23 for any coordinates on the guard band */
#if defined(__ARM_ARCH_6M__)
        pdda_first_by_step(d, qa, ra, dy, off);
#else /* a divide instruction is cheaper than the steps */
        floor_div32(ra * dy + dx * off + den - 1, den, &q, &r);
        pdda_set(d, qa + q, (uint32_t)r);
#endif
    } else {
        int64_t q64, r64;
        floor_div64((int64_t)ra * dy + (int64_t)dx * off + den - 1, den, &q64, &r64);
        pdda_set(d, (int32_t)(qa + q64), (uint32_t)r64);
    }
}

void shade__pdda_init(pdda *d, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int32_t row)
{
    pdda_init(d, xa, ya, xb, yb, row);
}

/* Gradients past this (a sliver of almost no area) are cut to it, so that the products with
 * offsets below 2^19 stay in 64 bits; such a triangle covers next to no pixel centres. */
#define GRAD_MAX (INT64_C(1) << 42)

static inline int64_t clamp_grad(int64_t g, uint8_t *cut)
{
    if ((uint64_t)g + (uint64_t)GRAD_MAX > 2 * (uint64_t)GRAD_MAX) { /* outside [-MAX, MAX]: rare */
        *cut = 1;
        return g > 0 ? GRAD_MAX : -GRAD_MAX;
    }
    return g;
}

#if defined(__SIZEOF_INT128__) && !defined(__arm__)
#define SETUP_M64 1 /* a 64-bit host's short form of the quotients (recip.h, recip_div_flip_m64) */
#else
#define SETUP_M64 0
#endif

/* The gradient of the plane through (0, 0, a0), (dx0, dy0, a1), (dx1, dy1, a2), per pixel:
 * d/dx and d/dy, each a division by twice the signed area den, done as a multiplication by
 * its reciprocal rd (recip.h; neg: den < 0). The numerators are (d1 dy1 - d2 dy0) 16 and
 * (d2 dx0 - d1 dx1) 16 for d1 = a1 - a0 and d2 = a2 - a0, each below 2^33, so below 2^56.
 * short_form (a constant where it is inlined): on a 64-bit host, the same quotients from m64,
 * rd's mantissa shifted for them (recip.h, recip_div_flip_m64), when rd's scale is 64 or less.
 * Set-up's loop comes in one copy for each (tri_planes): callgrind, the teapot's Gouraud frame
 * 3,847,685 -> 3,826,218 instructions, the sphere's 1,321,134 -> 1,313,966. */
static inline __attribute__((always_inline)) void plane_of(int64_t nx, int64_t ny, const shade_recip *rd, int neg,
                                                           uint64_t m64, int short_form, int64_t *gx, int64_t *gy,
                                                           uint8_t *cut)
{
#if SETUP_M64
    if (short_form) {
        *gx = recip_div_flip_m64(nx, neg, m64);
        *gy = recip_div_flip_m64(ny, neg, m64);
    } else
#endif
    {
        (void)m64, (void)short_form;
        *gx = recip_div_flip(nx, neg, *rd);
        *gy = recip_div_flip(ny, neg, *rd);
    }
    if (cut) { /* NULL: set-up found that no gradient can pass GRAD_MAX */
        *gx = clamp_grad(*gx, cut);
        *gy = clamp_grad(*gy, cut);
    }
}

static inline void plane(int64_t d1, int64_t d2, const int32_t dx[2], const int32_t dy[2], const shade_recip *rd, int neg,
                         uint64_t m64, int short_form, int64_t *gx, int64_t *gy, uint8_t *cut)
{
    plane_of((recip_smul64(d1, dy[1]) - recip_smul64(d2, dy[0])) * 16,
             (recip_smul64(d2, dx[0]) - recip_smul64(d1, dx[1])) * 16, rd, neg, m64, short_form, gx, gy, cut);
}

/* The same for differences that fit 32 bits once divided by 2^sh (exactly): Gouraud's
 * intensities (below 2^25, sh 0) and depth, whose differences are whole steps of 2^16 (a
 * vertex's z16 in q16_16, sh 16). A 32 x 32-bit product is one instruction on a Cortex-M3
 * where a 64 x 32-bit one is three, and on an M0 a short inline sequence instead of a
 * library call; the values are the same. Measured under QEMU -icount, the sphere's Gouraud
 * frame: M3 52.1 -> 51.8 instructions a covered pixel, M0 101.5 -> 100.7. */
#if defined(__arm__) /* a host's 64-bit product is one instruction too: the tests would only add */
/* (forced inline, as plane_of: GCC kept one copy of each out of line, called four times a
 * triangle; an385 Gouraud 104.1 -> 103.7 -> 101.8 instructions a covered pixel with the two,
 * M3 sphere 46.9 -> 46.4) */
static inline __attribute__((always_inline)) void plane32(int32_t e1, int32_t e2, unsigned sh, const int32_t dx[2],
                                                          const int32_t dy[2], const shade_recip *rd, int neg,
                                                          int64_t *gx, int64_t *gy, uint8_t *cut)
{
    plane_of((recip_smul(e1, dy[1]) - recip_smul(e2, dy[0])) * (16 << sh),
             (recip_smul(e2, dx[0]) - recip_smul(e1, dx[1])) * (16 << sh), rd, neg, 0, 0, gx, gy, cut);
}
#endif

/* Intensities within this of 0 or full scale may step past it (the plane's rounding over the
 * longest edge and span is far less), so such a triangle's spans are kept in range. */
#define CLAMP_MARGIN (1 << 14)

/* A triangle's planes at the first pixel centre of its first row (offsets ox, oy from v0):
 * each value's gradients and its start, into t->v (tri_rec). Offsets from v0 are below 2^19,
 * the gradients of anything on screen far below 2^40, so the products fit in 64 bits; values
 * and steps wrap modulo 2^32 like the stepping itself, which is exact for every value that
 * lies on the screen inside the triangle. m64, short_form: as plane_of's. */
static inline __attribute__((always_inline)) void tri_planes(tri_rec *t, const pvert *v0, const pvert *v1,
                                                             const pvert *v2, const int32_t dx[2], const int32_t dy[2],
                                                             const shade_recip *rd, int neg, uint64_t m64, int short_form,
                                                             int32_t ox, int32_t oy, uint32_t step, uint8_t *cut,
                                                             unsigned na)
{
    const unsigned nv = TRI_VALS(na);
    int64_t gx, gy;
    /* unrolled (the values are 1, 4 or 7): callgrind, the teapot's Gouraud frame 3,808,553 ->
     * 3,787,011 instructions; QEMU, the micro:bit's 141.8 -> 138.6 instructions a covered pixel
     * and the Cortex-M0 sphere's stack 3,200 -> 2,904 bytes, for 8 KB more of its flash */
    _Pragma("GCC unroll 7") for (unsigned k = 0; k < nv; k++) { /* depth, then the attributes */
        const int64_t a0 = k ? (int64_t)v0->a[k - 1] : (int64_t)v0->z, a1 = k ? (int64_t)v1->a[k - 1] : (int64_t)v1->z,
                      a2 = k ? (int64_t)v2->a[k - 1] : (int64_t)v2->z;
#if defined(__arm__)
        if (k == 0)
            plane32((int32_t)shade_asr64(a1 - a0, 16), (int32_t)shade_asr64(a2 - a0, 16), 16, dx, dy, rd, neg, &gx, &gy, cut);
        else if (na == 3) /* Gouraud */
            plane32((int32_t)(a1 - a0), (int32_t)(a2 - a0), 0, dx, dy, rd, neg, &gx, &gy, cut);
        else
#endif
            plane(a1 - a0, a2 - a0, dx, dy, rd, neg, m64, short_form, &gx, &gy, cut);
        t->v[nv + k] = (uint32_t)gx;
        t->v[2 * nv + k] = (uint32_t)gy + (uint32_t)gx * step;
        t->v[k] = (uint32_t)(a0 + shade_asr64(recip_smul64(gx, ox) + recip_smul64(gy, oy), 4));
    }
}

/* One body per mode (na its attributes, a constant where it is inlined), so that the loop
 * over the values unrolls and picks depth or an attribute with no test. */
static inline __attribute__((always_inline)) void tri_setup_body(const frame *f, tri_rec *t, const pvert *pv,
                                                                   int32_t row, unsigned na)
{
    const pvert *v0, *v1, *v2; /* top, middle, bottom */
    tri_sort_y(pv, &v0, &v1, &v2);
    const int32_t dx[2] = {v1->x_q4 - v0->x_q4, v2->x_q4 - v0->x_q4};
    const int32_t dy[2] = {v1->y_q4 - v0->y_q4, v2->y_q4 - v0->y_q4};
    const int64_t den = recip_smul(dx[0], dy[1]) - recip_smul(dx[1], dy[0]); /* never 0 here */

    t->short_left = den < 0; /* v1 lies left of the long edge v0 -> v2 */
    t->y_switch = (int16_t)first_row(v1->y_q4);
    t->x1 = v1->x_q4, t->y1 = v1->y_q4, t->x2 = v2->x_q4, t->y2 = v2->y_q4;
    pdda *lng = t->short_left ? &t->right : &t->left, *shrt = t->short_left ? &t->left : &t->right;
    TRI_PDDA_INIT(lng, v0->x_q4, v0->y_q4, v2->x_q4, v2->y_q4, row);
    if (row < t->y_switch) {
        TRI_PDDA_INIT(shrt, v0->x_q4, v0->y_q4, v1->x_q4, v1->y_q4, row);
    } else {
        TRI_PDDA_INIT(shrt, v1->x_q4, v1->y_q4, v2->x_q4, v2->y_q4, row);
        t->y_switch = -1; /* already past it */
    }
    /* h.y_last is set (active.c) */
    const int32_t y_event = t->y_switch > 0 && t->y_switch - 1 < t->h.y_last ? t->y_switch - 1 : t->h.y_last;
    t->event_rows = (int16_t)(y_event - row + 1);

    /* the planes at the first pixel centre of this row */
    const int32_t ox = 16 * t->left.p + 8 - v0->x_q4, oy = 16 * row + 8 - v0->y_q4;
    const uint32_t step = (uint32_t)t->left.step;
    uint8_t cut_flag = 0, *cut = &cut_flag;
    /* |d1|, |d2| < 2^33 bound each gradient by 2^37 S / |den| + 1, S the sum of the edge
     * differences' magnitudes: below GRAD_MAX = 2^42 when S < 16 |den|, as for all but
     * slivers, whose gradients alone then take the tests. On a Cortex-M each test is a 64-bit
     * compare; on a host the loop without them is a copy of its own, for the values of Gouraud
     * and Phong (flat's one value gains nothing by it): callgrind, the teapot's Gouraud frame
     * 3,826,218 -> 3,808,553 instructions. */
    const int small_grads =
        (int64_t)(recip_mag32(dx[0]) + recip_mag32(dx[1]) + recip_mag32(dy[0]) + recip_mag32(dy[1])) < 16 * (den < 0 ? -den : den);
    const shade_recip rd = recip_of((uint64_t)(den < 0 ? -den : den));
    const int neg = den < 0;
#if SETUP_M64
    /* the quotients' short form, in a loop of its own, when the scale allows it (recip.h) */
    if (rd.sh <= 64 && na > 0 && small_grads)
        tri_planes(t, v0, v1, v2, dx, dy, &rd, neg, (uint64_t)rd.m << (64 - rd.sh), 1, ox, oy, step, NULL, na);
    else if (rd.sh <= 64)
        tri_planes(t, v0, v1, v2, dx, dy, &rd, neg, (uint64_t)rd.m << (64 - rd.sh), 1, ox, oy, step, cut, na);
    else
        tri_planes(t, v0, v1, v2, dx, dy, &rd, neg, 0, 0, ox, oy, step, cut, na);
#else
    tri_planes(t, v0, v1, v2, dx, dy, &rd, neg, 0, 0, ox, oy, step, small_grads ? NULL : cut, na);
#endif
    t->h.clamp = cut_flag;
    if (na == 3) /* Gouraud; this loop and the next unrolled, each 0.1 % off the teapot's frame */
        _Pragma("GCC unroll 3") for (unsigned c = 0; c < 3; c++) {
            t->v[1 + c] += HALF_STEP;
            /* outside [CLAMP_MARGIN, max - CLAMP_MARGIN], one unsigned compare each */
            const uint32_t span = (uint32_t)(f->chan_max[c] - 2 * CLAMP_MARGIN);
            t->h.clamp |= (uint32_t)(pv[0].a[c] - CLAMP_MARGIN) > span || (uint32_t)(pv[1].a[c] - CLAMP_MARGIN) > span ||
                          (uint32_t)(pv[2].a[c] - CLAMP_MARGIN) > span;
        }
    /* its vertices within the frame's columns: then so is every row's span, from the first
     * pixel centre right of the left edge (at 0 or more) to the last left of the right edge
     * (at w - 1 or less), on both sides of the switch, so the walker cuts none */
    const uint32_t w_q4 = 16u * f->w; /* x in [0, w_q4]: one unsigned compare each */
    t->h.plain = !t->h.clamp && (uint32_t)v0->x_q4 <= w_q4 && (uint32_t)v1->x_q4 <= w_q4 && (uint32_t)v2->x_q4 <= w_q4;
#if TRI_RGB64
    if (na == 3 && tri_rgb64(f, t->h.clamp)) /* values, steps and row increments: each as one number */
        _Pragma("GCC unroll 3") for (unsigned k = 0; k < 3; k++) {
            uint32_t *const a = t->v + k * TRI_VALS(3) + 1;
            const uint64_t c = rgb64_pack(a[0], a[1], a[2]);
            rgb64_put(a, c);
            a[2] = 0;
        }
#endif
}

void shade__tri_setup(const frame *f, tri_rec *t, const pvert *pv, int32_t row)
{
    switch (f->nattr) {
    case 0: tri_setup_body(f, t, pv, row, 0); break;
    case 3: tri_setup_body(f, t, pv, row, 3); break;
    default: tri_setup_body(f, t, pv, row, 6); break;
    }
}

/* Row `row` reached the middle vertex: the short side goes on along v1 -> v2. When that side
 * is the left edge, the values move with its new first pixel and its new step gives new row
 * increments (the same plane: nothing but the pixel changes). */
void shade__tri_switch(const frame *f, tri_rec *t, int32_t row)
{
    if (!t->short_left) {
        TRI_PDDA_INIT(&t->right, t->x1, t->y1, t->x2, t->y2, row);
        return;
    }
    const int32_t p_old = t->left.p, step_old = t->left.step;
    TRI_PDDA_INIT(&t->left, t->x1, t->y1, t->x2, t->y2, row);
    const uint32_t moved = (uint32_t)(t->left.p - p_old), restep = (uint32_t)(t->left.step - step_old);
    const unsigned nv = TRI_VALS(f->nattr);
    uint32_t *v = t->v;
#if TRI_RGB64
    if (tri_rgb64(f, t->h.clamp)) { /* depth, then the channels as one number (frame.h) */
        v[0] += v[nv] * moved;
        v[2 * nv] += v[nv] * restep;
        const uint64_t dc = rgb64_get(v + nv + 1);
        rgb64_put(v + 1, rgb64_get(v + 1) + dc * (uint64_t)(int64_t)(int32_t)moved);
        rgb64_put(v + 2 * nv + 1, rgb64_get(v + 2 * nv + 1) + dc * (uint64_t)(int64_t)(int32_t)restep);
        return;
    }
#endif
    for (unsigned k = 0; k < nv; k++) {
        v[k] += v[nv + k] * moved;
        v[2 * nv + k] += v[nv + k] * restep;
    }
}

/* a0 + (a1 - a0) l1 + (a2 - a0) l2 for q16 weights, rounded */
static inline int64_t bary_q16(int64_t a0, int64_t a1, int64_t a2, uint32_t l1, uint32_t l2)
{
    return a0 + shade_asr64((a1 - a0) * l1 + (a2 - a0) * l2 + 32768, 16);
}

/* A tiny triangle's pixels (frame.h, tiny_rec): each candidate centre tested by the raster's
 * rules (covers_xy's tests in 32 bits), and each covered one shaded at its centre from its
 * barycentric weights, l1 = u / den and l2 = w / den for v1 and v2 in q16: two 32-bit
 * divisions a pixel for all its values (each within 2^-17 of the exact weight, a far smaller
 * error than the output's). */
/* A tiny triangle's covered pixel centres among columns c0..c1 on rows r0..r1, exactly by the
 * raster's rules, each shaded from the plane's value at its centre: its row less r0 (dy),
 * column, depth and pixel, in row order; returns how many. For a tiny_rec's rows and for one
 * drawn on its one row straight away (shade__tiny_direct) alike. */
static inline __attribute__((always_inline)) unsigned tiny_pixels(const frame *f, const rec_head *h, const pvert *pv,
                                                                  int32_t c0, int32_t c1, int32_t r0, int32_t r1,
                                                                  uint8_t *dy, int16_t *x, uint32_t *z, uint8_t (*px)[3])
{
    const pvert *v0, *v1, *v2; /* top, middle, bottom */
    tri_sort_y(pv, &v0, &v1, &v2);
    const int32_t den = side32(v0, v2, v1->x_q4, v1->y_q4); /* twice the signed area */
    const int short_left = den < 0;
    const uint32_t uden = (uint32_t)(den < 0 ? -den : den);
    const unsigned na = f->nattr;
    const int gouraud565 = na == 3 && f->format == SHADE_RGB565;
    unsigned n = 0;
    /* the edge values' steps a pixel along a row (side32 is linear in px) */
    const int32_t dlng = 16 * (v2->y_q4 - v0->y_q4), dup = 16 * (v1->y_q4 - v0->y_q4), dlow = 16 * (v2->y_q4 - v1->y_q4);
    for (int32_t j = r0; j <= r1; j++) {
        const int32_t py = 16 * j + 8, px0 = 16 * c0 + 8;
        if (py < v0->y_q4 || py >= v2->y_q4)
            continue;
        const int upper = py < v1->y_q4;
        /* covers_xy in 32 bits, written out to keep its edge values: the long edge v0 -> v2 and
         * the short side's edge on this row, each from the row's first candidate stepped on */
        int32_t lng = side32(v0, v2, px0, py) - dlng, up = side32(v0, v1, px0, py) - dup;
        int32_t low = upper ? 0 : side32(v1, v2, px0, py) - dlow;
        for (int32_t i = c0; i <= c1; i++) {
            lng += dlng, up += dup, low += dlow;
            const int32_t shrt = upper ? up : low;
            if (!(short_left ? shrt >= 0 && lng < 0 : lng >= 0 && shrt < 0))
                continue;
            /* v1's weight times den is lng, v2's is -up; inside, both take den's sign */
            const int32_t u = lng, w = -up;
            const uint32_t l1 = ((uint32_t)(den < 0 ? -u : u) * 65536u + uden / 2) / uden;
            const uint32_t l2 = ((uint32_t)(den < 0 ? -w : w) * 65536u + uden / 2) / uden;
            int32_t a[MAX_ATTRS]; /* unrolled for up to six: the teapot -0.3 % */
            _Pragma("GCC unroll 6") for (unsigned k = 0; k < na; k++)
                a[k] = (int32_t)bary_q16(v0->a[k], v1->a[k], v2->a[k], l1, l2);
            z[n] = (uint32_t)bary_q16(v0->z, v1->z, v2->z, l1, l2);
            x[n] = (int16_t)i;
            dy[n] = (uint8_t)(j - r0);
            if (gouraud565) { /* span.c's shade__tiny_shade for it, inline: the common tiny pixel
                                 (the teapot's frame -1.0 %) */
                const uint32_t wd = shade__tiny_word565(f, a); /* most significant byte first */
                px[n][0] = (uint8_t)(wd >> 8), px[n][1] = (uint8_t)wd;
            } else {
                shade__tiny_shade(f, h, a, px[n]);
            }
            n++;
        }
    }
    return n;
}

void shade__tiny_setup(const frame *f, tiny_rec *t, const pvert *pv, const tri_box *b)
{
    t->top = (int16_t)b->r0;
    t->n = (uint8_t)tiny_pixels(f, &t->h, pv, b->c0, b->c1, b->r0, b->r1, t->dy, t->x, t->z, t->px);
    t->at = 0;
}


unsigned shade__tiny_direct(const frame *f, const rec_head *h, const pvert *pv, int32_t c0, int32_t c1, int32_t row,
                            int16_t *x, uint32_t *z, uint8_t (*px)[3])
{
    uint8_t dy[TINY_CENTRES];
    return tiny_pixels(f, h, pv, c0, c1, row, row, dy, x, z, px);
}

/* The tiny triangles whose candidate pixel centres lie on this row alone (the polygon pass
 * filed them under it: drawn-list entries first..end - 1, frame.h, bucket, tri_rows), drawn
 * after the row's spans straight from the vertex cache, with no record: each one's pixels
 * found and shaded as a tiny_rec's are (tiny_pixels), then stored as span.c's tiny_row stores
 * a record's (shade__tiny_put), with the same counts. Here rather than in span.c so that
 * tiny_pixels inlines into it. */
static inline __attribute__((always_inline)) void tiny_direct_row(frame *f, int32_t y, uint32_t first, uint32_t end, shade_shading mode)
{
    int32_t hi_all = f->touch_hi;
    uint32_t spans = 0, tested = 0, fresh = 0;
    const unsigned bpp = f->bpp;
    for (uint32_t j = first; j < end; j++) {
        const uint32_t g = shade__list_get(f, j);
        const uint8_t oi = shade__object_of(f, g);
        const objstate *o = &f->obj[oi];
        const uint32_t p = g - o->first_polygon;
        const shade_mesh *m = f->s->objects[oi].mesh;
        const uint16_t *idx = m->indices + 3 * p;
        pvert pv[3];
        if (!shade__load_triangle(f, o, m, idx, pv, mode, f->format))
            continue; /* cannot happen: the polygon pass took it from the cache band */
        rec_head h;
        h.object = oi;
        if (mode == SHADE_FLAT) {
            const uint32_t rgb = shade__flat_colour(f, oi, p); /* 0x00RRGGBB */
            shade_pack_pixel(h.flat_px, f->format, rgb >> 16, (rgb >> 8) & 0xFFu, rgb & 0xFFu);
        }
        int32_t c0, c1; /* its candidate columns (the polygon pass found them on this row alone) */
        (void)tri_cols(f, pv[0].x_q4, pv[1].x_q4, pv[2].x_q4, &c0, &c1);
        int16_t xs[TINY_CENTRES];
        uint32_t zs[TINY_CENTRES];
        uint8_t pxs[TINY_CENTRES][3], dy[TINY_CENTRES];
        const unsigned n = tiny_pixels(f, &h, pv, c0, c1, y, y, dy, xs, zs, pxs);
        if (n == 0)
            continue; /* cannot happen: the polygon pass found it covers this row */
        for (unsigned k = 0; k < n; k++)
            fresh += shade__tiny_put(f->row, f->zrow, bpp, xs[k], zs[k], pxs[k]);
        const int32_t hi = xs[n - 1] + 1;
        hi_all = hi > hi_all ? hi : hi_all;
        tested += (uint32_t)(hi - xs[0]);
        spans++;
    }
    f->touch_hi = hi_all; /* as span.c's tiny_row counts a tiny record's row */
    f->st.spans += spans;
    f->st.span_pixels += tested;
    f->st.pixels_covered += fresh;
}

void shade__tiny_direct_row(frame *f, int32_t y, uint32_t first, uint32_t end)
{
    switch (f->s->shading) {
    case SHADE_FLAT: tiny_direct_row(f, y, first, end, SHADE_FLAT); break;
    case SHADE_GOURAUD: tiny_direct_row(f, y, first, end, SHADE_GOURAUD); break;
    default: tiny_direct_row(f, y, first, end, SHADE_PHONG); break;
    }
}

/* One body per mode, as the triangle's (na its attributes, a constant where it is inlined). */
static inline __attribute__((always_inline)) uint16_t ngon_setup_body(frame *f, ngon_rec *g, const pvert *pv,
                                                                      unsigned n, int32_t row, unsigned na)
{
    uint16_t head = NIL;
    int32_t y_last = -1;
    /* Gouraud: a vertex within CLAMP_MARGIN of 0 or full scale, one unsigned compare each, as
     * for a triangle; the bounds in locals, as the records' stores below could change f's.
     * (tri_setup keeps its own form, short-circuit over its three vertices: this loop shared
     * with it measured worse, M3 sphere 49.4 -> 49.7.) */
    uint8_t clamp = 0;
    if (na == 3) { /* Gouraud */
        const uint32_t s0 = (uint32_t)(f->chan_max[0] - 2 * CLAMP_MARGIN),
                       s1 = (uint32_t)(f->chan_max[1] - 2 * CLAMP_MARGIN),
                       s2 = (uint32_t)(f->chan_max[2] - 2 * CLAMP_MARGIN);
        for (unsigned k = 0; k < n; k++) /* a vertex's three at once: no branch between them */
            clamp |= (uint8_t)(((uint32_t)(pv[k].a[0] - CLAMP_MARGIN) > s0) | ((uint32_t)(pv[k].a[1] - CLAMP_MARGIN) > s1) |
                               ((uint32_t)(pv[k].a[2] - CLAMP_MARGIN) > s2));
    }
    g->h.clamp = clamp;
    for (unsigned k = 0; k < n; k++) {
        const pvert *a = &pv[k], *b = &pv[k + 1 < n ? k + 1 : 0];
        if (a->y_q4 == b->y_q4)
            continue;
        const pvert *top = a->y_q4 < b->y_q4 ? a : b, *bot = a->y_q4 < b->y_q4 ? b : a;
        int32_t r0 = first_row(top->y_q4), r1 = last_row(bot->y_q4);
        r0 = r0 < row ? row : r0;
        r1 = r1 > f->h - 1 ? f->h - 1 : r1;
        if (r0 > r1)
            continue;
        const uint16_t i = f->free_rec; /* the polygon pass made room */
        nedge_rec *e = rec_at(f, i);
        f->free_rec = e->h.next;
        e->h.kind = REC_NEDGE;
        e->h.y_last = (int16_t)r1;
        e->y_first = (int16_t)r0;
        shade__dda_init(&e->x, top->x_q4, top->y_q4, bot->x_q4, bot->y_q4, r0);
        const int32_t dy = bot->y_q4 - top->y_q4, off = 16 * r0 + 8 - top->y_q4;
        const int64_t dxq = (int64_t)(bot->x_q4 - top->x_q4) * 4096; /* q28_4 to q16_16 */
        /* the textbook's dI = (I2 - I1) / (y2 - y1) for every value, by one reciprocal */
        const shade_recip rdy = recip_of32((uint32_t)dy);
        if (off < 16) { /* the usual case, the edge's top within a row above its first */
            /* step_edge_delta_start's values, exactly, with each numerator's scale taken out
             * of it (recip_div_shl): 16 for a row times x's 2^12 (q28_4 to q16_16), depth's
             * 2^16 (a vertex's depth is whole z16: vertex.c) and Gouraud's 1 (intensities
             * below 2^24), so t is 16, 20 and 4 */
            const int64_t dx = recip_div_shl(bot->x_q4 - top->x_q4, 16, rdy);
            e->dx_q16 = (int32_t)(uint32_t)dx;
            e->x_q16 = (int32_t)(uint32_t)((int64_t)top->x_q4 * 4096 + shade_asr64(dx * off, 4));
            const int64_t dz = recip_div_shl((int32_t)(bot->z >> 16) - (int32_t)(top->z >> 16), 20, rdy);
            e->dz = (uint32_t)dz;
            e->z = (uint32_t)(top->z + shade_asr64(dz * off, 4));
            if (na == 3) /* Gouraud */
                for (unsigned c = 0; c < na; c++) {
                    const int32_t d = (int32_t)recip_div_shl(bot->a[c] - top->a[c], 4, rdy); /* < 2^29 */
                    e->attr[na + c] = d;
                    e->attr[c] = (int32_t)(top->a[c] + shade_asr64(recip_smul(d, off), 4));
                }
            else
                for (unsigned c = 0; c < na; c++)
                    e->attr[na + c] = step_edge_delta_start(top->a[c], bot->a[c], rdy, off, &e->attr[c]);
        } else { /* rows below its top (it starts above the frame): by the ratio directly */
            e->dx_q16 = (int32_t)recip_div(dxq * 16, rdy);
            e->x_q16 = (int32_t)((int64_t)top->x_q4 * 4096 + recip_div(dxq * off, rdy));
            e->dz = (uint32_t)step_edge_delta(top->z, bot->z, rdy);
            e->z = (uint32_t)step_edge_start(top->z, bot->z, rdy, off);
            for (unsigned c = 0; c < na; c++) {
                e->attr[c] = step_edge_start(top->a[c], bot->a[c], rdy, off);
                e->attr[na + c] = step_edge_delta(top->a[c], bot->a[c], rdy);
            }
        }
        uint16_t *link = &head; /* into the list by first row */
        while (*link != NIL && ((const nedge_rec *)rec_at(f, *link))->y_first <= e->y_first)
            link = &((nedge_rec *)rec_at(f, *link))->h.next;
        e->h.next = *link;
        *link = i;
        y_last = r1 > y_last ? r1 : y_last;
    }
    /* Monotone when the sign of dy changes exactly twice going round (flat edges aside). */
    unsigned turns = 0;
    int first = 0, last = 0;
    for (unsigned k = 0; k < n; k++) {
        const int32_t ya = pv[k].y_q4, yb = pv[k + 1 < n ? k + 1 : 0].y_q4;
        const int dir = yb > ya ? 1 : yb < ya ? -1 : 0;
        if (dir == 0)
            continue;
        turns += last != 0 && dir != last;
        first = first ? first : dir;
        last = dir;
    }
    turns += first != last; /* and round from the last edge to the first */
    /* (a polygon with rows has an edge down each side; the row takes the first two on trust) */
    g->monotone = turns <= 2 && head != NIL && ((const nedge_rec *)rec_at(f, head))->h.next != NIL;
    g->h.y_last = (int16_t)y_last;
    g->edges = head;
    return head;
}

uint16_t shade__ngon_setup(frame *f, ngon_rec *g, const pvert *pv, unsigned n, int32_t row)
{
    switch (f->nattr) {
    case 0: return ngon_setup_body(f, g, pv, n, row, 0);
    case 3: return ngon_setup_body(f, g, pv, n, row, 3);
    default: return ngon_setup_body(f, g, pv, n, row, 6);
    }
}

uint32_t shade__flat_colour(const frame *f, uint8_t oi, uint32_t p)
{
    const objstate *o = &f->obj[oi];
    const shade_mesh *m = f->s->objects[oi].mesh;
    /* stored (shade_face_normals) or found: the same values */
    shade_vec3_q14 n = m->face_normals ? m->face_normals[p] : shade__face_normal_fast(m, p);
    n = shade__eye_normal(o, n);
    uint32_t r, g, b;
    if (o->phong_fast) { /* directional lights, viewer at infinity: the vertices' fast model */
        uint32_t rgb[3]; /* q8_16 with half a step added */
        phong_fast_lit(&o->fl, o->fl.dir, o->fl_spec, 2 * n.x, 2 * n.y, 2 * n.z, 2 * n.z, rgb);
        r = rgb[0] >> 16, g = rgb[1] >> 16, b = rgb[2] >> 16;
    } else {
        int64_t e[3];
        shade__eye_point(o, shade__mesh_point(m, m->indices[shade_mesh_poly_first(m, p)]), e);
        const shade_vec3 pt = {(int32_t)e[0], (int32_t)e[1], (int32_t)e[2]};
        const shade_vec3 n16 = {4 * n.x, 4 * n.y, 4 * n.z};
        int32_t rgb[3];
        shade_illuminate(&o->light, n16, pt, rgb);
        r = (uint32_t)(rgb[0] + 32768) >> 16, g = (uint32_t)(rgb[1] + 32768) >> 16, b = (uint32_t)(rgb[2] + 32768) >> 16;
    }
    return r << 16 | g << 8 | b;
}
