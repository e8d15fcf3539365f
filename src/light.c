/* light.c - the illumination model: ambient + Lambert diffuse + Phong specular. */
#include "lighting.h"

/* Coefficients above twice full scale would let one term overflow int32 (it is at most
 * coefficient_q8 * 2^14 < 2^31), and are far past anything the display can show anyway. */
#define COEF_Q8_MAX 131071

static int64_t clamp_unit16(shade_q16 v) /* a colour or coefficient, kept in [0, 16] */
{
    return v < 0 ? 0 : v > 16 * SHADE_ONE_Q16 ? 16 * SHADE_ONE_Q16 : v;
}

/* a * b * c (each q16_16) times 255, as q16_16 display units: q8_16 of 0..255. */
static int64_t product_q16(shade_q16 a, shade_q16 b, shade_q16 c)
{
    const int64_t ab = shade_round_shift(clamp_unit16(a) * clamp_unit16(b), 16); /* <= 2^24 */
    return shade_round_shift(ab * clamp_unit16(c), 16) * 255;                  /* <= 2^36 */
}

static int32_t coef_q8(shade_q16 a, shade_q16 b, shade_q16 c)
{
    const int64_t v = shade_round_shift(product_q16(a, b, c), 8);
    return v > COEF_Q8_MAX ? COEF_Q8_MAX : (int32_t)v;
}

void shade_lighting_setup(shade_lighting *out, const shade_material *mat, shade_rgb ambient,
                          const shade_light *lights, uint8_t count, const shade_transform *view,
                          int local_viewer)
{
    const shade_q16 col[3] = {mat->colour.r, mat->colour.g, mat->colour.b};
    const shade_q16 amb[3] = {ambient.r, ambient.g, ambient.b};
    for (int c = 0; c < 3; c++) {
        const int64_t a = product_q16(mat->ambient, amb[c], col[c]);
        out->ambient_q16[c] = a > 2 * 255 * SHADE_ONE_Q16 ? 2 * 255 * SHADE_ONE_Q16 : (int32_t)a;
    }
    out->count = count > SHADE_MAX_LIGHTS ? SHADE_MAX_LIGHTS : count;
    out->local_viewer = local_viewer != 0;
    out->has_point = out->local_viewer;
    out->shininess = mat->shininess == 0 ? 1 : mat->shininess > 1024 ? 1024 : mat->shininess;
    for (uint8_t i = 0; i < out->count; i++) {
        const shade_light *l = &lights[i];
        shade_lit *o = &out->light[i];
        const shade_q16 lc[3] = {l->colour.r, l->colour.g, l->colour.b};
        o->is_point = l->kind == SHADE_LIGHT_POINT;
        if (o->is_point) {
            o->pos = shade_transform_point(view, l->vec);
            o->dir.x = o->dir.y = o->dir.z = 0;
            out->has_point = 1;
        } else {
            o->dir = shade_mat3_apply(&view->rot, l->vec);
            shade_normalize_q16(&o->dir);
            o->pos.x = o->pos.y = o->pos.z = 0;
        }
        for (int c = 0; c < 3; c++) {
            o->diffuse_q8[c] = coef_q8(mat->diffuse, col[c], lc[c]);
            o->specular_q8[c] = coef_q8(mat->specular, SHADE_ONE_Q16, lc[c]);
        }
    }
}

int32_t shade_pow_q16(int32_t x_q16, uint32_t n)
{
    /* Squarings in q2_30 so that rounding does not pile up over ten of them. */
    uint64_t r = UINT64_C(1) << 30;
    uint64_t base = (uint64_t)(x_q16 < 0 ? 0 : x_q16 > SHADE_ONE_Q16 ? SHADE_ONE_Q16 : x_q16) << 14;
    while (n != 0) {
        if (n & 1u)
            r = (r * base + (UINT64_C(1) << 29)) >> 30;
        base = (base * base + (UINT64_C(1) << 29)) >> 30;
        n >>= 1;
    }
    return (int32_t)((r + (1u << 13)) >> 14);
}

static int32_t dot_q16(shade_vec3 a, shade_vec3 b) /* unit vectors: q16_16 result */
{
    return (int32_t)shade_round_shift(shade_dot_q32(a, b), 16);
}

static int32_t clamp_display(int32_t v)
{
    return v < 0 ? 0 : v > 255 * SHADE_ONE_Q16 ? 255 * SHADE_ONE_Q16 : v;
}

/* Per pixel under Phong, so written for speed: channels unrolled, the view vector only made
 * when some light has a specular term. */
void shade_illuminate(const shade_lighting *l, shade_vec3 n, shade_vec3 p, int32_t rgb_q16[3])
{
    int32_t r = l->ambient_q16[0], g = l->ambient_q16[1], b = l->ambient_q16[2];
    shade_vec3 v = {0, 0, SHADE_ONE_Q16};
    if (l->local_viewer) {
        v.x = shade_sat32(-(int64_t)p.x), v.y = shade_sat32(-(int64_t)p.y), v.z = shade_sat32(-(int64_t)p.z);
        shade_normalize_q16(&v);
    }
    for (const shade_lit *li = l->light, *end = l->light + l->count; li < end; li++) {
        shade_vec3 pl;
        const shade_vec3 *ld = &li->dir;
        if (li->is_point) {
            pl.x = shade_sat32((int64_t)li->pos.x - p.x);
            pl.y = shade_sat32((int64_t)li->pos.y - p.y);
            pl.z = shade_sat32((int64_t)li->pos.z - p.z);
            if (shade_normalize_q16(&pl) != 0)
                continue; /* the surface point is at the light: no direction to shade by */
            ld = &pl;
        }
        const int32_t ndotl = dot_q16(n, *ld);
        if (ndotl <= 0)
            continue;
        /* N.L may pass 1 by the normal's rounding, and the largest coefficient (COEF_Q8_MAX)
         * times a little over 2^14 passes 2^31: the products unsigned, where they fit */
        const uint32_t ndotl_q14 = (uint32_t)(ndotl + 2) >> 2;
        r += (int32_t)(((uint32_t)li->diffuse_q8[0] * ndotl_q14) >> 6);
        g += (int32_t)(((uint32_t)li->diffuse_q8[1] * ndotl_q14) >> 6);
        b += (int32_t)(((uint32_t)li->diffuse_q8[2] * ndotl_q14) >> 6);
        if (li->specular_q8[0] | li->specular_q8[1] | li->specular_q8[2]) {
            /* R.V with R = 2(N.L)N - L */
            const int32_t rv =
                (int32_t)shade_round_shift(2 * (int64_t)ndotl * dot_q16(n, v), 16) - dot_q16(*ld, v);
            if (rv > 0) {
                const int32_t sp = (shade_pow_q16(rv, l->shininess) + 2) >> 2; /* q2_14 */
                r += (li->specular_q8[0] * sp) >> 6;
                g += (li->specular_q8[1] * sp) >> 6;
                b += (li->specular_q8[2] * sp) >> 6;
            }
        }
    }
    rgb_q16[0] = clamp_display(r);
    rgb_q16[1] = clamp_display(g);
    rgb_q16[2] = clamp_display(b);
}
