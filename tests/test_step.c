/* test_step.c - incremental stepping does not drift: after k steps (k up to 4096) the stepped
 * value stays within half an output step of the direct formula, for the edge and span steps
 * of intensity (q8_16), normals (q2_30) and depth (q2_30). Edge x is stepped exactly (a DDA
 * with remainder), which test_stages checks row by row. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "test_util.h"

#include "step.h"

static uint64_t rng_state = 0x243F6A8885A308D3u;
static uint64_t rnd(void) { return tu_rand64(&rng_state); }

static int32_t rand_in(int32_t lo, int32_t hi)
{
    return lo + (int32_t)(rnd() % (uint64_t)((int64_t)hi - lo + 1));
}

typedef struct quantity { const char *name; int32_t lo, hi; double output_step; } quantity;

static const quantity quantities[] = {
    {"intensity q8_16", 0, 255 * 65536, 65536.0},
    {"normal q2_30", -(1 << 30), 1 << 30, 65536.0},
    {"depth q2_30", 1 << 15, (1 << 30) - (1 << 15), 16384.0},
};

/* Down an edge: rows k = 0..n-1 at centres yoff + 16 k below the top vertex. */
static void test_edge_drift(void **state)
{
    (void)state;
    for (size_t q = 0; q < sizeof quantities / sizeof quantities[0]; q++) {
        double worst = 0;
        for (int trial = 0; trial < 300; trial++) {
            const int32_t rows = trial < 20 ? 4096 : rand_in(2, 4096);
            const int32_t yoff = rand_in(0, 15);
            const int32_t dy = 16 * (rows - 1) + yoff + rand_in(1, 16); /* q28_4 edge height */
            const int32_t a0 = rand_in(quantities[q].lo, quantities[q].hi);
            const int32_t a1 = rand_in(quantities[q].lo, quantities[q].hi);
            const shade_recip r = recip_of((uint64_t)dy);
            const int32_t d = step_edge_delta(a0, a1, r);
            int32_t v = step_edge_start(a0, a1, r, yoff);
            for (int32_t k = 0; k < rows; k++) {
                const double y = yoff + 16.0 * k; /* equation (1): ratio of y */
                const double direct = a0 + ((double)a1 - a0) * y / dy;
                worst = fmax(worst, fabs(v - direct) / quantities[q].output_step);
                if (k + 1 < rows)
                    v = step_add(v, d);
            }
        }
        print_message("edge %-16s worst drift %.4f output steps over up to 4096 rows\n",
                      quantities[q].name, worst);
        assert_true(worst < 0.5);
    }
}

/* Along a span: pixels k = 0..n-1 at centres off + k right of the left edge. */
/* An n-gon edge's start from its step (step_edge_delta_start): modulo 2^32, within two units
 * and the reciprocal's 2^-29 of the step (recip.h) of the direct ratio a0 + (a1 - a0) off / dy
 * written out in exact integers, for values of every size a value takes (32 bits signed or
 * unsigned: a depth, a normal's q2_30), steep and flat edges (a step that wraps in 32 bits
 * must not carry its wrap into the start) and every offset under a row. */
static void test_edge_start(void **state)
{
    (void)state;
    long worst = 0;
    for (int trial = 0; trial < 1000000; trial++) {
        const unsigned bits = 1 + (unsigned)(rnd() % 32);
        const int64_t a0 = (int64_t)(rnd() >> (64 - bits)) - (trial & 1 ? 0 : (INT64_C(1) << (bits - 1)));
        const int64_t a1 = (int64_t)(rnd() >> (64 - bits)) - (trial & 2 ? 0 : (INT64_C(1) << (bits - 1)));
        const int32_t dy = 1 + (int32_t)(rnd() % (trial % 3 ? 64 : 65536)), off = (int32_t)(rnd() % 16);
        int32_t start;
        const int32_t d = step_edge_delta_start(a0, a1, recip_of((uint64_t)dy), off, &start);
        assert_int_equal(d, step_edge_delta(a0, a1, recip_of((uint64_t)dy)));
        /* the exact value, floor((a0 dy + (a1 - a0) off) / dy), |numerator| < 2^54 */
        const int64_t num = a0 * dy + (a1 - a0) * off;
        const int64_t exact = num >= 0 ? num / dy : -((-num + dy - 1) / dy);
        const int64_t diff = (int32_t)(uint32_t)((uint64_t)start - (uint64_t)exact);
        const int64_t err = diff < 0 ? -diff : diff, step = (a1 - a0) * 16 / dy;
        if ((double)err > 2.0 + fabs((double)step) * 0x1p-29)
            fail_msg("a0 %lld a1 %lld dy %d off %d: start %d, exact %lld", (long long)a0, (long long)a1, dy, off, start,
                     (long long)exact);
        worst = err > worst ? (long)err : worst;
    }
    print_message("edge start from its step: within %ld units of the ratio\n", worst);
}

static void test_span_drift(void **state)
{
    (void)state;
    for (size_t q = 0; q < sizeof quantities / sizeof quantities[0]; q++) {
        double worst = 0;
        for (int trial = 0; trial < 300; trial++) {
            const int32_t n = trial < 20 ? 4096 : rand_in(2, 4096);
            const int64_t off = rand_in(0, 65535);                           /* q16 */
            const int64_t w = (int64_t)(n - 1) * 65536 + off + rand_in(1, 65536); /* q16 span */
            const int32_t a = rand_in(quantities[q].lo, quantities[q].hi);
            const int32_t b = rand_in(quantities[q].lo, quantities[q].hi);
            const int64_t recip = step_span_recip(w);
            const int32_t d = step_span_delta(a, b, recip);
            int32_t v = step_span_start(a, d, off);
            for (int32_t k = 0; k < n; k++) {
                const double x = ((double)off + 65536.0 * k) / (double)w; /* equation (2): ratio of x */
                const double direct = a + ((double)b - a) * x;
                worst = fmax(worst, fabs(v - direct) / quantities[q].output_step);
                v = step_add(v, d);
            }
        }
        print_message("span %-16s worst drift %.4f output steps over up to 4096 pixels\n",
                      quantities[q].name, worst);
        assert_true(worst < 0.5);
    }
}

/* Division by a reciprocal (recip.h) against the exact quotient rounded to nearest: within a
 * unit plus 2^-29 of the quotient, for divisors of every size up to 2^62. */
/* The Cortex-M0's inline 32 x 32 -> 64 and 64 x 32 products (recip.h) against the plain ones:
 * the corners of the ranges and four million random pairs, of every bit length; the
 * Cortex-M's rounding shift from 32-bit halves against the 64-bit one; the M0's leading-zero
 * count against the builtin. */
static void test_mul_halves(void **state)
{
    (void)state;
    static const uint32_t edge[] = {0, 1, 2, 0x7FFFu, 0x8000u, 0xFFFFu, 0x10000u, 0x7FFFFFFFu, 0x80000000u, 0xFFFF8000u,
                                    0xFFFF7FFFu, 0xFFFFFFFEu, 0xFFFFFFFFu, 0x12345678u};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (size_t j = 0; j < sizeof edge / sizeof edge[0]; j++) {
            assert_true(recip_umul_halves(edge[i], edge[j]) == (uint64_t)edge[i] * edge[j]);
            assert_true(recip_smul_halves((int32_t)edge[i], (int32_t)edge[j]) == (int64_t)(int32_t)edge[i] * (int32_t)edge[j]);
        }
    for (int trial = 0; trial < 4000000; trial++) {
        const uint32_t a = (uint32_t)rnd() >> (rnd() % 32), b = (uint32_t)rnd() >> (rnd() % 32);
        if (recip_umul_halves(a, b) != (uint64_t)a * b || recip_smul_halves((int32_t)a, (int32_t)b) != (int64_t)(int32_t)a * (int32_t)b ||
            (uint64_t)recip_smul64((int64_t)(int32_t)a * (1 << (trial % 3)), (int32_t)b) !=
                (uint64_t)((int64_t)(int32_t)a * (1 << (trial % 3))) * (uint64_t)(int64_t)(int32_t)b)
            fail_msg("%08x x %08x", a, b);
        /* signed factors of every bit length, small negative ones too (the 16-bit short cuts) */
        const int32_t sa = (int32_t)(uint32_t)rnd() / (1 << (rnd() % 31)), sb = (int32_t)(uint32_t)rnd() / (1 << (rnd() % 31));
        if (recip_smul_halves(sa, sb) != (int64_t)sa * sb || recip_smul_halves_full(sa, sb) != (int64_t)sa * sb)
            fail_msg("%d x %d", sa, sb);
        /* the 64 x 32 form modulo 2^64, for a of every bit length and sign */
        const uint64_t a64 = rnd() >> (rnd() % 64);
        const uint64_t want = a64 * (uint64_t)(int64_t)(int32_t)b;
        if ((uint64_t)recip_smul64_m0((int64_t)a64, (int32_t)b) != want)
            fail_msg("%016llx x %08x", (unsigned long long)a64, b);
    }
    /* the rounding shift from 32-bit halves against the 64-bit one: every count, v of every
     * bit length below 2^63, and the values around each carry */
    for (unsigned k = 1; k <= 62; k++) {
        for (int trial = 0; trial < 20000; trial++) {
            uint64_t v = (rnd() >> 1) >> (rnd() % 63);
            if (trial % 4 == 0) /* just below and at a half: the rounding's carry */
                v = (((v >> k) << k | (UINT64_C(1) << (k - 1))) - (uint64_t)(trial % 8 == 0)) & INT64_MAX;
            if (recip_shr_round_halves(v, k) != (v + (UINT64_C(1) << (k - 1))) >> k)
                fail_msg("%016llx >> %u", (unsigned long long)v, k);
        }
        const uint64_t top = INT64_MAX - (UINT64_C(1) << (k - 1)); /* the largest v whose add fits */
        assert_true(recip_shr_round_halves(top, k) == (top + (UINT64_C(1) << (k - 1))) >> k);
        assert_true(recip_shr_round_halves(0, k) == 0);
        /* the round's carry out of the low half: 32 ones from bit k, and the bit below set */
        const uint64_t ones = ((UINT64_C(0xFFFFFFFF) << k) | (UINT64_C(1) << (k - 1))) & INT64_MAX;
        assert_true(recip_shr_round_halves(ones, k) == (ones + (UINT64_C(1) << (k - 1))) >> k);
    }
    /* the M0's leading-zero count against the builtin: every bit length, each with random bits below */
    for (unsigned bit = 0; bit < 64; bit++)
        for (int trial = 0; trial < 1000; trial++) {
            const uint64_t below = bit ? rnd() & ((UINT64_C(1) << bit) - 1) : 0, w = UINT64_C(1) << bit | below;
            if (recip_clz64_halving(w) != (unsigned)__builtin_clzll(w))
                fail_msg("clz %016llx", (unsigned long long)w);
        }
    /* the M0's reciprocal estimate without a division, at every divisor it takes */
    for (uint32_t d = (1u << 15) + 1; d <= 1u << 16; d++)
        if (recip_q16_newton(d) != 0xFFFFFFFFu / d)
            fail_msg("recip_q16_newton(%u) = %u, not %u", d, recip_q16_newton(d), 0xFFFFFFFFu / d);
    static const uint64_t edge64[] = {0, 1, 0xFFFFFFFFu, UINT64_C(0x100000000), UINT64_C(0x7FFFFFFFFFFFFFFF),
                                      UINT64_C(0x8000000000000000), UINT64_C(0xFFFFFFFFFFFFFFFF)};
    for (size_t i = 0; i < sizeof edge64 / sizeof edge64[0]; i++)
        for (size_t j = 0; j < sizeof edge / sizeof edge[0]; j++)
            assert_true((uint64_t)recip_smul64_m0((int64_t)edge64[i], (int32_t)edge[j]) ==
                        edge64[i] * (uint64_t)(int64_t)(int32_t)edge[j]);
}

/* A 64-bit host's quotient from one 128-bit product (recip.h, recip_div_mag) is the halves'
 * form's, which a Cortex-M takes: numerators of every size below 2^63, reciprocals of every
 * divisor (scales 32 to 94), and the extremes of both; and for scales up to 64 set-up's short
 * form (recip_div_flip_m64) is the same signed quotient. */
static void test_recip_div_mag_forms(void **state)
{
    (void)state;
    unsigned long cases = 0, short_cases = 0;
    for (int trial = 0; trial < 2000000; trial++) {
        const unsigned db = 1 + (unsigned)(rnd() % 63), nb = (unsigned)(rnd() % 64);
        const uint64_t d = (rnd() >> (64 - db)) | 1u;
        uint64_t a = nb ? rnd() >> (64 - nb) : 0;
        a = trial % 97 == 0 ? (UINT64_C(1) << 63) - 1 : a >> 1; /* below 2^63 */
        shade_recip r = recip_of(d);
        if (trial % 101 == 0)
            r.m = UINT32_MAX;
        assert_true(r.sh >= 32 && r.sh <= 94);
        if (recip_div_mag(a, r) != recip_div_mag_halves(a, r))
            fail_msg("a %llu m %u sh %u: %llu against %llu", (unsigned long long)a, r.m, r.sh,
                     (unsigned long long)recip_div_mag(a, r), (unsigned long long)recip_div_mag_halves(a, r));
        cases++;
#if defined(__SIZEOF_INT128__) && !defined(__arm__)
        /* set-up's short form for a scale of 64 or less (recip.h), with either sign and flip */
        if (r.sh <= 64) {
            const int64_t n = (int64_t)a * (trial & 1 ? -1 : 1);
            const int flip = trial >> 1 & 1;
            const int64_t want = recip_div_flip(n, flip, r), got = recip_div_flip_m64(n, flip, (uint64_t)r.m << (64 - r.sh));
            if (got != want)
                fail_msg("n %lld m %u sh %u flip %d: %lld against %lld", (long long)n, r.m, r.sh, flip, (long long)got,
                         (long long)want);
            short_cases++;
        }
#endif
    }
    print_message("recip_div_mag: %lu quotients, both forms the same; %lu of them the short form's too\n", cases,
                  short_cases);
}

static void test_recip(void **state)
{
    (void)state;
    unsigned long exact = 0, cases = 0;
    for (int trial = 0; trial < 2000000; trial++) {
        const unsigned db = 1 + (unsigned)(rnd() % 62), nb = 1 + (unsigned)(rnd() % 62);
        const uint64_t d = (rnd() >> (64 - db)) | 1u;
        const int64_t n = (int64_t)(rnd() >> (64 - nb)) * (rnd() & 1 ? -1 : 1); /* |n| < 2^62 */
        const int64_t want = shade_div_round(n, (int64_t)d), got = recip_div(n, recip_of(d));
        const double err = fabs((double)got - (double)want), q = fabs((double)want);
        assert_true(err <= 1.0 + q * 0x1p-29);
        exact += got == want;
        cases++;
    }
    print_message("recip: %lu quotients, %.2f%% exactly rounded, the rest within 2^-29\n", cases,
                  100.0 * (double)exact / (double)cases);
    /* by a product of two divisors' reciprocals, as the projection divides by depth times tan:
     * depth in [2^4, 2^31), tan in [2^8, 2^24] */
    for (int trial = 0; trial < 200000; trial++) {
        const uint64_t d = 16 + rnd() % ((UINT64_C(1) << 31) - 16), t = 256 + rnd() % ((1u << 24) - 255);
        const int64_t n = (int64_t)(rnd() >> 2) * (rnd() & 1 ? -1 : 1);
        const shade_recip r = recip_mul(recip_of(d), recip_of(t));
        assert_true(r.sh >= 32 && r.sh - 32 < 64);
        const double want = (double)n / ((double)d * (double)t);
        assert_true(fabs((double)recip_div(n, r) - want) <= 1.0 + fabs(want) * 0x1p-27);
    }
}

/* recip_of32, for divisors of one word, is recip_of exactly: every bit length, both ends. */
static void test_recip_of32(void **state)
{
    (void)state;
    for (int trial = 0; trial < 1000000; trial++) {
        const unsigned bits = 1 + (unsigned)(rnd() % 32);
        const uint32_t d = (uint32_t)(rnd() >> (64 - bits)) | 1u;
        const shade_recip a = recip_of32(d), b = recip_of(d);
        assert_int_equal(a.m, b.m);
        assert_int_equal(a.sh, b.sh);
    }
    static const uint32_t ends[6] = {1, 2, 3, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu};
    for (int k = 0; k < 6; k++) {
        assert_int_equal(recip_of32(ends[k]).m, recip_of(ends[k]).m);
        assert_int_equal(recip_of32(ends[k]).sh, recip_of(ends[k]).sh);
    }
}

/* recip_div_shl, the n-gon edges' short form, gives recip_div's quotient of a 2^t exactly. */
static void test_recip_div_shl(void **state)
{
    (void)state;
    unsigned long cases = 0;
    for (int trial = 0; trial < 2000000; trial++) {
        const unsigned t = (unsigned)(rnd() % 32), ab = 1 + (unsigned)(rnd() % 31), db = 1 + (unsigned)(rnd() % 40);
        const uint64_t d = (rnd() >> (64 - db)) | 1u;
        const shade_recip r = recip_of(d);
        if (r.sh - t < 1 || r.sh - t > 62)
            continue;
        const int32_t a = (int32_t)(rnd() >> (64 - ab)) * (rnd() & 1 ? -1 : 1); /* |a| < 2^31 */
        assert_true(recip_div_shl(a, t, r) == recip_div((int64_t)a * ((int64_t)1 << t), r));
        cases++;
    }
    assert_true(cases > 1000000);
    /* the ends of its range: sh - t = 1 and 62 */
    const shade_recip one = recip_of(1), big = recip_of((UINT64_C(1) << 30) + 1);
    assert_true(one.sh - 31 == 1 && big.sh == 62);
    assert_true(recip_div_shl(INT32_MAX, 31, one) == recip_div((int64_t)INT32_MAX << 31, one));
    assert_true(recip_div_shl(-INT32_MAX, 0, big) == recip_div(-(int64_t)INT32_MAX, big));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edge_drift),
        cmocka_unit_test(test_edge_start),
        cmocka_unit_test(test_span_drift),
        cmocka_unit_test(test_recip), cmocka_unit_test(test_recip_div_mag_forms), cmocka_unit_test(test_recip_of32), cmocka_unit_test(test_recip_div_shl),
        cmocka_unit_test(test_mul_halves),
    };
    return cmocka_run_group_tests_name("step", tests, NULL, NULL);
}
