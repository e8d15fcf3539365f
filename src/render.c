/* render.c - one frame, from the scene to the sink.
 *
 *  1. vertex pass (vertex.c): every vertex once into the vertex cache.
 *  2. polygon pass: each polygon assembled (clip.c), culled, and each drawn one listed with its
 *     top row (work.c); the records each row will hold are counted, so that an undersized work
 *     area is refused before any row is sent. The list is then sorted by row.
 *  3. scanlines, top to bottom: the row's polygons join the active list (active.c, set-up in
 *     setup.c), the row is cleared, every active polygon fills its spans and steps down
 *     (span.c), and the finished row goes to the sink.
 */
#include "frame.h"

#include <string.h> /* memset, memcpy: freestanding C has them */

const char *shade_status_text(shade_status s)
{
    switch (s) {
    case SHADE_OK: return "ok";
    case SHADE_ERR_ARGS: return "bad argument (NULL pointer, size, camera or light out of range)";
    case SHADE_ERR_MESH: return "invalid mesh (bad polygon size or index out of range)";
    case SHADE_ERR_WORK: return "work area too small for the vertex cache and rows";
    case SHADE_ERR_EDGES: return "work area too small for the drawn polygons and active edges (see edges_needed)";
    case SHADE_ERR_SINK: return "the row sink reported an error";
    }
    return "unknown status";
}

void shade_turn_objects(shade_object *out, const shade_object *in, uint8_t count, uint32_t turns_q16)
{
    const shade_mat3 yaw = shade_mat3_rotate(1, turns_q16);
    for (uint8_t i = 0; i < count; i++) {
        const shade_mat3 rot = shade_mat3_mul(&yaw, &in[i].model.rot);
        out[i] = in[i];
        out[i].model.rot = rot;
    }
}

/* A transform's products stay inside 64 bits when its rotation elements are in [-2, 2] and
 * its scale in (0, 256]. */
static int check_transform(const shade_transform *t)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (t->rot.m[i][j] > 2 * SHADE_ONE_Q16 || t->rot.m[i][j] < -2 * SHADE_ONE_Q16)
                return 0;
    return t->scale > 0 && t->scale <= 256 * SHADE_ONE_Q16;
}

static int check_scene(const shade_scene *s, const shade_target *t)
{
    if (!s || !t || !s->objects || s->object_count == 0 || s->object_count > SHADE_MAX_OBJECTS)
        return 0;
    if (t->sink && !t->sink->write_row)
        return 0;
    if (!check_transform(&s->camera.view))
        return 0;
    for (uint8_t i = 0; i < s->object_count; i++)
        if (!check_transform(&s->objects[i].model))
            return 0;
    if (t->width == 0 || t->height == 0 || t->width > SHADE_MAX_SIZE || t->height > SHADE_MAX_SIZE)
        return 0;
    if (t->format != SHADE_GRAY8 && t->format != SHADE_RGB565 && t->format != SHADE_RGB888)
        return 0;
    if (s->shading != SHADE_FLAT && s->shading != SHADE_GOURAUD && s->shading != SHADE_PHONG)
        return 0;
    if (s->light_count > SHADE_MAX_LIGHTS || (s->light_count && !s->lights))
        return 0;
    const shade_camera *c = &s->camera;
    /* tan in [1/256, 256], near in [1/4096, 256] units: the projection's products stay in 64 bits */
    return c->tan_half_x >= 256 && c->tan_half_x <= (256 << 16) && c->tan_half_y >= 256 &&
           c->tan_half_y <= (256 << 16) && c->near >= 16 && c->near <= (256 << 16);
}

/* The lowest set bit's place in w (w != 0). A Cortex-M0 has no bit count: a de Bruijn
 * sequence's table, where GCC's builtin would be a library call. */
static inline unsigned low_bit32(uint32_t w)
{
#if defined(__ARM_ARCH_6M__)
    static const uint8_t place[32] = {0,  1,  28, 2,  29, 14, 24, 3, 30, 22, 20, 15, 25, 17, 4,  8,
                                      31, 27, 13, 23, 21, 19, 16, 7, 26, 12, 18, 6,  11, 5,  10, 9};
    return place[((w & (0u - w)) * 0x077CB531u) >> 27];
#else
    return (unsigned)__builtin_ctz(w);
#endif
}

/* One drawable polygon (records recs on rows top..bottom; 0: it draws nothing; -1: a tiny
 * triangle drawn on row top alone, without a record) into the drawn list and the per-row
 * counts. Entries past the list's room are counted, not kept: the
 * render then stops. */
static inline __attribute__((always_inline)) void list_drawn(frame *f, uint32_t g, int32_t top, int32_t bottom,
                                                             int32_t recs)
{
    if (recs == 0) {
        f->st.polygons_skipped++;
        return;
    }
    uint32_t key = 2u * (uint32_t)top; /* frame.h, bucket */
    if (recs > 0) {
        f->rec_delta[top] += recs;
        f->rec_delta[bottom + 1] -= recs;
    } else { /* -1: a tiny triangle on one row, drawn there without a record */
        key++;
    }
    if (f->st.polygons_drawn < f->list_room)
        shade__list_put(f, f->st.polygons_drawn, g, (int32_t)key);
    shade__bucket_set(f, key, shade__bucket(f, key) + 1);
    f->st.polygons_drawn++;
}

/* A polygon that is not a triangle in the cache band: through build_polygon (clip.c). */
static void list_general(frame *f, uint8_t i, uint32_t p)
{
    pvert pv[CLIP_VERTS];
    unsigned n = 3;
    int clipped = 0;
    int32_t top = 0, bottom = 0;
    const int r = shade__build_polygon(f, i, p, 0, pv, &n, &clipped);
    f->st.polygons_clipped += (uint32_t)clipped;
    if (r == BUILD_CULLED) {
        f->st.polygons_culled++;
        return;
    }
    const int32_t recs = shade__poly_rows(f, pv, n, r, 0, &top, &bottom);
    list_drawn(f, f->obj[i].first_polygon + p, top, bottom, recs);
}

/* Lists every drawable polygon with its top row, counts them per row, and counts the records
 * each row holds. A triangle mesh's triangles come straight from the cache (frame.h) in a loop
 * of their own (one loop with the mesh's kind tested inside took the teapot's frame 0.7 % more).
 * Out of line, so that its polygon (a clipped one's vertices) is not on the stack beneath the
 * rows', which assemble polygons of their own (a micro:bit has 4 KB of stack). */
static __attribute__((noinline)) void polygon_pass(frame *f)
{
    for (int32_t y = 0; y <= f->h; y++)
        f->rec_delta[y] = 0;
    memset(f->bucket, 0, (f->wide_links ? 4u : 2u) * (2u * f->h + 1u)); /* the keys' counts (frame.h, bucket) */
    const int cull = !(f->s->flags & SHADE_NO_CULL);
    const int32_t cx = 8 * f->w, cy = 8 * f->h;
    for (uint8_t i = 0; i < f->s->object_count; i++) {
        const shade_mesh *m = f->s->objects[i].mesh;
        const uint32_t first = f->obj[i].first_polygon;
        if (!shade__triangle_mesh(m)) {
            for (uint32_t w = 0; w < (m->polygon_count + 31u) / 32u; w++) /* none tiny (frame.h, facing) */
                f->facing[f->obj[i].facing_word + w] = UINT32_MAX;
            for (uint32_t p = 0; p < m->polygon_count; p++)
                list_general(f, i, p);
            continue;
        }
        const vcache *vc = f->vc + f->obj[i].first_vertex;
        uint32_t *const bits = f->facing + f->obj[i].facing_word;
        if (!f->obj[i].face_cull) /* every face kept (the vertex pass found none ahead), none yet tiny */
            for (uint32_t w = 0; w < (m->polygon_count + 31u) / 32u; w++)
                bits[w] = UINT32_MAX;
        uint32_t culled = 0, visited = 0;
        /* the faces the bits keep, a word at a time: one found away by the vertex pass (vertex.c,
         * face_pass) costs nothing here, its vertices unplaced */
        const uint32_t words = (m->polygon_count + 31u) / 32u;
        for (uint32_t wi = 0; wi < words; wi++) {
            uint32_t word = bits[wi]; /* a copy: a tiny face's bit is cleared below */
            if (wi + 1 == words && (m->polygon_count & 31u)) /* none past the last face */
                word &= (1u << (m->polygon_count & 31u)) - 1u;
            for (; word; word &= word - 1u) {
                const uint32_t p = 32u * wi + low_bit32(word);
                const uint16_t *const idx = m->indices + 3 * (size_t)p;
                visited++;
                const vcache *c0 = &vc[idx[0]], *c1 = &vc[idx[1]], *c2 = &vc[idx[2]];
                const int r = shade__classify_triangle(c0, c1, c2, cull);
                if (r == BUILD_CULLED) {
                    culled++;
                    continue;
                }
                if (r == BUILD_GENERAL) {
                    list_general(f, i, p);
                    continue;
                }
                int32_t top = 0, bottom = 0, row = 0, recs = 0;
                if (r == BUILD_DRAW)
                    recs = tri_rows(f, cx + c0->x, cy + c0->y, cx + c1->x, cy + c1->y, cx + c2->x, cy + c2->y, &top,
                                    &bottom, &row);
                if (recs == 3) { /* tiny on one row: drawn there straight from the cache, no record */
                    list_drawn(f, first + p, row, row, -1);
                    continue;
                }
                if (recs == 2) /* tiny, for activation: its bit cleared, its face bit read (frame.h, facing) */
                    bits[p >> 5] &= ~(1u << (p & 31));
                list_drawn(f, first + p, top, bottom, recs != 0);
            }
        }
        f->st.polygons_culled += culled + (m->polygon_count - visited);
    }
    int64_t active = 0;
    for (int32_t y = 0; y < f->h; y++) {
        active += f->rec_delta[y];
        if (active > f->st.edges_needed)
            f->st.edges_needed = (uint32_t)active;
    }
}

#if defined(__arm__) && defined(__thumb__)
/* n words of v from p (row_u32: the pixel row too), sixteen a step as four store-multiples of
 * four registers holding v: the one piece of assembly in the library, because GCC makes
 * single stores of a C loop (eleven instructions for eight words with the loop, where two
 * store-multiples take five) and newlib's memset takes more for its byte and alignment cases.
 * STMIA with four low registers and write-back is Thumb-1, so the M0 runs it too. Measured
 * under QEMU -icount, the sphere's Gouraud frame: eight words a step against the C loop, M3
 * 53.6 -> 52.2 instructions a covered pixel and M0 105.1 -> 103.6; sixteen against eight,
 * M3 50.2 -> 49.9 and M0 96.2 -> 95.9. */
static void fill_words(uint8_t *p, uint32_t n, uint32_t v)
{
    row_u32 *w = (row_u32 *)(void *)p;
    register uint32_t a __asm__("r3") = v, b __asm__("r4") = v, c __asm__("r5") = v, d __asm__("r6") = v;
    for (; n >= 16; n -= 16)
        __asm__ volatile("stmia %0!, {%1, %2, %3, %4}\n\tstmia %0!, {%1, %2, %3, %4}\n\t"
                         "stmia %0!, {%1, %2, %3, %4}\n\tstmia %0!, {%1, %2, %3, %4}"
                         : "+l"(w)
                         : "l"(a), "l"(b), "l"(c), "l"(d)
                         : "memory");
    if (n & 8)
        __asm__ volatile("stmia %0!, {%1, %2, %3, %4}\n\tstmia %0!, {%1, %2, %3, %4}"
                         : "+l"(w)
                         : "l"(a), "l"(b), "l"(c), "l"(d)
                         : "memory");
    if (n & 4) /* the rest by its bits (a loop of single stores GCC would make a memset call) */
        __asm__ volatile("stmia %0!, {%1, %2, %3, %4}" : "+l"(w) : "l"(a), "l"(b), "l"(c), "l"(d) : "memory");
    if (n & 2)
        __asm__ volatile("stmia %0!, {%1, %2}" : "+l"(w) : "l"(a), "l"(b) : "memory");
    if (n & 1)
        *w = v;
}
#define CLEAR_WORDS(p, n, v) fill_words((uint8_t *)(void *)(p), (n), (v))
#define CLEAR_ANY_WORD 1 /* fill_words stores any word, not only a repeated byte */
#else /* a host's memset is the fastest there is */
#define CLEAR_WORDS(p, n, v) memset((p), (int)((v) & 0xFFu), 4 * (size_t)(n))
#define CLEAR_ANY_WORD 0
#endif

/* Background into the pixel row and zero (nothing yet) into the depth row from x0 to x1: the
 * whole row once a frame, then after each row only the hull its spans touched. Whole words
 * from the word boundary at or below x0 (rows are 8-byte aligned and sized: see work.c), of a
 * pattern of whole pixels (a word holds two RGB565 pixels, four grey ones; RGB888 repeats
 * every three words); a background of one repeated byte goes the way of the depth row. */
static void clear_row(frame *f, const uint32_t pattern[3], int32_t x0, int32_t x1)
{
    if (x0 >= x1)
        return;
    CLEAR_WORDS(f->zrow + x0, (uint32_t)(x1 - x0), 0u);
    const uint32_t b0 = (uint32_t)x0 * f->bpp, b1 = (uint32_t)x1 * f->bpp;
    uint8_t *w = f->row;
    if (f->bg_byte >= 0 || (CLEAR_ANY_WORD && f->bpp != 3)) {
        /* one byte repeated (black, white, any grey), or on a Cortex-M any one word (two RGB565
         * pixels, four grey ones): whole words, as below */
        CLEAR_WORDS(w + 4 * (b0 / 4), (b1 + 3) / 4 - b0 / 4, pattern[0]);
    } else if (f->bpp != 3) {
        const uint32_t p = pattern[0];
        for (uint32_t i = b0 / 4; i < (b1 + 3) / 4; i++)
            ROW_STORE32(w + 4 * i, p);
    } else {
        for (uint32_t i = b0 / 4, k = i % 3; i < (b1 + 3) / 4; i++, k = k == 2 ? 0 : k + 1)
            ROW_STORE32(w + 4 * i, pattern[k]);
    }
    f->touch_hi = 0;
}

shade_status shade__frame_start(frame *f, const shade_scene *s, const shade_target *t, shade_work_dims *d)
{
    f->st = (shade_stats){0};
    if (!check_scene(s, t))
        return SHADE_ERR_ARGS;
    for (uint8_t i = 0; i < s->object_count; i++)
        if (shade_mesh_check(s->objects[i].mesh) != 0)
            return SHADE_ERR_MESH;
    shade_scene_dims(s, t->width, t->height, t->format, d);
    if (d->vertices > (UINT32_C(1) << 24) || d->polygons > (UINT32_C(1) << 24))
        return SHADE_ERR_ARGS;
    d->edges = 0;
    f->s = s;
    f->w = t->width;
    f->h = t->height;
    f->format = t->format;
    f->bpp = shade_format_bytes(t->format);
    f->nattr = shade__attrs_for(s->shading);
    for (int k = 0; k < 3; k++)
        f->chan_max[k] = (f->format == SHADE_RGB565 ? (k == 1 ? 63 : 31) : 255) * SHADE_ONE_Q16;
    /* Band half-widths per unit depth: tan * band / (W / 2), capped at 2^30 so that the
     * product with any depth fits in 64 bits. */
    const int64_t tx = s->camera.tan_half_x, ty = s->camera.tan_half_y, cap = INT64_C(1) << 30;
    const int64_t kx = tx * (2 * GUARD_Q4 / 16) / t->width, ky = ty * (2 * GUARD_Q4 / 16) / t->height;
    const int64_t cx = tx * (2 * CLIP_PX) / t->width, cy = ty * (2 * CLIP_PX) / t->height;
    f->guard_kx_q16 = kx > cap ? cap : kx;
    f->guard_ky_q16 = ky > cap ? cap : ky;
    f->clip_kx_q16 = cx > cap ? cap : cx;
    f->clip_ky_q16 = cy > cap ? cap : cy;
    f->proj_kx = shade__proj_scale(f->w, s->camera.tan_half_x);
    f->proj_ky = shade__proj_scale(f->h, s->camera.tan_half_y);
    return SHADE_OK;
}

/* 8 n / tan in q28_4 per unit of x / -z (half a frame of n pixels over tan) as a reciprocal's
 * mantissa and scale, (8 n 2^16) / tan_q16: n in [1, 4096] and tan in [2^8, 2^24] (check_scene)
 * keep 8 n 2^16 m below 2^63 and the scale in [9, 38]. Above 31 it is brought to 31 (a
 * quotient below 2 then, its mantissa still 24 bits or more), so that with a depth's scale,
 * at most 63, the projection's shift stays at most 62 (vertex.c, project). */
shade_recip shade__proj_scale(uint32_t n, int32_t tan_q16)
{
    shade_recip k = recip_scaled(recip_of((uint64_t)tan_q16), (uint64_t)(8 * n) << 16);
    if (k.sh > 31)
        k.m >>= k.sh - 31, k.sh = 31;
    return k;
}

shade_status shade_render(const shade_scene *s, const shade_target *t, void *work, size_t work_bytes,
                          shade_stats *stats)
{
    frame f;
    if (stats)
        *stats = (shade_stats){0};
    if (!work || ((uintptr_t)work & 7u))
        return SHADE_ERR_ARGS;
    shade_work_dims d;
    const shade_status started = shade__frame_start(&f, s, t, &d);
    if (started != SHADE_OK)
        return started;
    if (work_bytes < shade__fixed_bytes(&d))
        return SHADE_ERR_WORK;
    shade__layout(&f, &d, work, work_bytes);

    shade__object_setup(&f);
    shade__vertex_pass(&f);
    polygon_pass(&f);
    d.drawn = f.st.polygons_drawn;
    shade__layout_pool(&f, &d);
    f.st.edge_capacity = f.rec_capacity;
    if (stats)
        *stats = f.st;
    if (f.st.polygons_drawn > f.list_room || f.st.edges_needed > f.rec_capacity)
        return SHADE_ERR_EDGES;
    if (!t->sink)
        return SHADE_OK;

    shade__list_sort(&f, f.st.polygons_drawn, f.rec_delta); /* the counts are done with */
    shade__pool_init(&f, f.st.edges_needed);
    uint8_t bg[12];
    shade_pack_pixel(bg, f.format, s->background[0], s->background[1], s->background[2]);
    for (unsigned k = f.bpp; k < sizeof bg; k++)
        bg[k] = bg[k - f.bpp];
    uint32_t pattern[3];
    memcpy(pattern, bg, sizeof pattern);
    f.bg_byte = bg[0];
    for (unsigned k = 1; k < f.bpp; k++)
        f.bg_byte = bg[k] == bg[0] ? f.bg_byte : -1;
    const shade_sink *sink = t->sink;
    if (sink->begin_frame && sink->begin_frame(sink->user, f.w, f.h, f.format))
        return SHADE_ERR_SINK;
    clear_row(&f, pattern, 0, f.w);
    uint32_t next = shade__bucket(&f, 0); /* each key's first entry (frame.h, bucket) */
    for (int32_t y = 0; y < f.h; y++) {
        const uint32_t first = next, direct = shade__bucket(&f, 2u * (uint32_t)y + 1);
        next = shade__bucket(&f, 2u * (uint32_t)y + 2);
        f.last_ngon = NIL;
        if (first != direct)
            shade__activate_row(&f, y, first, direct);
        if (f.head_new != NIL)
            shade__merge_row(&f);
        shade__draw_row(&f, y);
        if (direct != next) /* after the row's spans, depth-tested */
            shade__tiny_direct_row(&f, y, direct, next);
        if (sink->write_row(sink->user, (uint16_t)y, f.row, f.w))
            return SHADE_ERR_SINK;
        clear_row(&f, pattern, 0, f.touch_hi);
    }
    if (sink->end_frame && sink->end_frame(sink->user))
        return SHADE_ERR_SINK;
    if (stats)
        *stats = f.st;
    return SHADE_OK;
}
