/* active.c - the active list: a polygon joins it on its top row as one record (a triangle) or
 * a header and one record per edge (an n-gon), and leaves it after its last row. Records come
 * from a free list in the pool; the polygon pass counted how many the busiest row needs. */
#include "frame.h"

static uint16_t take_rec(frame *f)
{
    const uint16_t i = f->free_rec; /* the polygon pass guaranteed room */
    f->free_rec = ((rec_head *)rec_at(f, i))->next;
    return i;
}

/* Forced inline on a host: left to itself, GCC moved it out of line once the n-gons' search
 * was beside it (x86 sphere +0.5 %). A Cortex-M0's inlined copies cost more than the call. */
#if defined(__arm__)
#define LEFT_OF_INLINE static
#else
#define LEFT_OF_INLINE static inline __attribute__((always_inline))
#endif

/* Whether triangle a's left edge lies left of b's on this row: by the exact crossing
 * ((x - 8) / 16 = p - 1 + (e + 1) / den, frame.h), and where they cross at one point (a shared
 * top vertex, as in every fan), by which goes left faster below it. */
LEFT_OF_INLINE int left_of(const tri_rec *a, const tri_rec *b)
{
    const pdda *l = &a->left, *r = &b->left;
    if (l->p != r->p)
        return l->p < r->p;
    const uint32_t ld = pdda_den(l), rd = pdda_den(r);
    const uint64_t fl = recip_umul(pdda_e(l) + 1, rd), fr = recip_umul(pdda_e(r) + 1, ld);
    if (fl != fr)
        return fl < fr;
    /* slopes: (step den + estep) / den is 16 dx / den, so |step den + estep| < 2^23 */
    const int32_t sl = l->step * (int32_t)ld + (int32_t)l->estep, sr = r->step * (int32_t)rd + (int32_t)r->estep;
    return recip_smul(sl, (int32_t)rd) < recip_smul(sr, (int32_t)ld); /* den < 2^20 */
}

/* The n-gons' search gives up after SORT_STEPS records: a long list would cost more to search
 * than its spans save. (The triangles need no limit: theirs is a merge, shade__merge_row.) */
#define SORT_STEPS 24

/* A convex n-gon's left crossing on this row (q28_4, its first two edges', which a monotone
 * n-gon always has: setup.c, span.c) into *x, for the n-gon list's order; 0 for one that is
 * not convex. */
static int ngon_left(const frame *f, const ngon_rec *g, int32_t *x)
{
    if (!g->monotone)
        return 0;
    const nedge_rec *a = rec_at(f, g->edges);
    const nedge_rec *b = rec_at(f, a->h.next);
    *x = a->x.xq < b->x.xq ? a->x.xq : b->x.xq;
    return 1;
}

/* Triangle record i (at h) into this row's new ones, in order (left_of): inline in activate,
 * and h passed in rather than found again from i, which after the record's stores GCC would
 * do by reloading the pool's address and stride (the teapot +0.4 %). A Shell sort of the
 * row's new ones in an array instead measured worse everywhere, the bunny at 1024x768 too,
 * whose rows take a hundred new triangles in no useful order. */
static inline __attribute__((always_inline)) void queue_tri(frame *f, rec_head *h, uint16_t i)
{
    uint16_t *link = &f->head_new;
    if (f->last_insert != NIL) {
        rec_head *last = rec_at(f, f->last_insert);
        if (!left_of((const tri_rec *)h, (const tri_rec *)last))
            link = &last->next;
    }
    while (*link != NIL) {
        rec_head *o = rec_at(f, *link);
        if (left_of((const tri_rec *)h, (const tri_rec *)o))
            break;
        link = &o->next;
    }
    h->next = *link;
    *link = i;
    f->last_insert = i;
}

/* One body per mode (a constant where it is inlined): the vertices' attributes and the flat
 * colour without a test of the mode for each. */
static inline __attribute__((always_inline)) void activate(frame *f, uint32_t g, int32_t row, shade_shading mode,
                                                           shade_format fmt)
{
    const uint8_t oi = shade__object_of(f, g);
    const uint32_t p = g - f->obj[oi].first_polygon;
    /* Assembled again rather than kept from the polygon pass: the cache holds everything a
     * triangle needs, and keeping set-up for every polygon would cost far more memory. */
    pvert pv[CLIP_VERTS];
    unsigned n = 3;
    int clipped;
    const shade_mesh *m = f->s->objects[oi].mesh;
    /* the short way (frame.h) for a polygon in the cache band, a triangle mesh's or another's
     * (an385 Gouraud 103.7 -> 102.4 instructions a covered pixel for the other), and the
     * general one, through the clipper, otherwise */
    const int loaded = shade__triangle_mesh(m) ? shade__load_triangle(f, &f->obj[oi], m, m->indices + 3 * p, pv, mode, fmt)
                                               : shade__load_polygon(f, &f->obj[oi], m, p, pv, &n, mode, fmt);
    if (!loaded && shade__build_polygon(f, oi, p, 1, pv, &n, &clipped) != BUILD_DRAW)
        return; /* cannot happen: the polygon pass filed only drawable polygons */
    const uint16_t i = take_rec(f);
    rec_head *h = rec_at(f, i);
    h->object = oi;
    if (mode == SHADE_FLAT) {
        const uint32_t rgb = shade__flat_colour(f, oi, p); /* 0x00RRGGBB */
        shade_pack_pixel(h->flat_px, f->format, rgb >> 16, (rgb >> 8) & 0xFFu, rgb & 0xFFu);
        if (f->format == SHADE_RGB565) /* twice, for a host's two-pixel stores (span.c) */
            memcpy(h->flat_px + 2, h->flat_px, 2);
    }
    tri_box b;
    const int tiny = !(f->facing[f->obj[oi].facing_word + (p >> 5)] >> (p & 31) & 1); /* render.c found it */
    if (n == 3 && tiny && shade__tiny_centres(f, pv, &b)) {
        h->kind = REC_TINY;
        h->y_last = (int16_t)b.r1;
        shade__tiny_setup(f, (tiny_rec *)h, pv, &b);
        h->next = f->head_tiny; /* a pixel or two, depth-tested anyway: a list of their own, so
                                   that the triangles' walker and search need not test kinds */
        f->head_tiny = i;
        return;
    }
    if (n == 3) {
        tri_rec *t = (tri_rec *)h;
        h->kind = REC_TRI;
        int32_t ymax = pv[0].y_q4 > pv[1].y_q4 ? pv[0].y_q4 : pv[1].y_q4;
        ymax = pv[2].y_q4 > ymax ? pv[2].y_q4 : ymax;
        const int32_t last = last_row(ymax);
        h->y_last = (int16_t)(last > f->h - 1 ? f->h - 1 : last);
        shade__tri_setup(f, t, pv, row);
    } else {
        h->kind = REC_NGON;
        shade__ngon_setup(f, (ngon_rec *)h, pv, n, row);
        /* n-gons in a list of their own, drawn after the triangles (whose spans would otherwise
         * land left of what the row has drawn and take the depth test: span.c), and the
         * convex ones among them in x order, as the triangles are (but Phong's, whose spans
         * are all depth-tested), the search from the row's last such insertion when that lies
         * to the left */
        uint16_t *link = &f->head_ngon;
        int32_t x, ox;
        if (mode != SHADE_PHONG && ngon_left(f, (const ngon_rec *)h, &x)) {
            if (f->last_ngon != NIL) {
                ngon_rec *o = rec_at(f, f->last_ngon);
                if (ngon_left(f, o, &ox) && ox <= x)
                    link = &o->h.next;
            }
            for (unsigned steps = 0; *link != NIL && steps < SORT_STEPS; steps++) {
                ngon_rec *o = rec_at(f, *link);
                if (ngon_left(f, o, &ox) && ox > x)
                    break;
                link = &o->h.next;
            }
            f->last_ngon = i;
        }
        h->next = *link;
        *link = i;
        return;
    }
    /* Triangles in the order of their first pixel on this row, so that the spans of a closed
     * mesh, which abut, come left to right and each lands beyond what the row has drawn: such a
     * span needs no depth test (span.c). The order is kept only where the list stays sorted on
     * its own, which it does while triangles do not cross; any order draws the same pixels.
     * A row's new triangles are sorted among themselves here, and merged into the list in one
     * pass once the row's activations are done (shade__merge_row): each insertion's search
     * then costs the few triangles joining on the row, not the list's length. The search
     * starts from the row's last insertion when that lies to the left: a row's triangles come
     * in the mesh's order, which runs right to left as often as left to right (a sphere's
     * rings, seen from one side or the other), and either way each goes in at once. Phong's
     * spans are all depth-tested (span.c): its triangles go in unsorted. */
    if (mode == SHADE_PHONG) {
        h->next = f->head_rec;
        f->head_rec = i;
        return;
    }
    queue_tri(f, h, i);
}

void shade__queue_tri(frame *f, uint16_t i) { queue_tri(f, rec_at(f, i), i); }

/* This row's new triangles (sorted, from shade__queue_tri) into the triangles' list, in one
 * pass that ends with the last of them. */
void shade__merge_row(frame *f)
{
    uint16_t n = f->head_new, *link = &f->head_rec;
    f->head_new = NIL;
    f->last_insert = NIL;
    while (n != NIL) {
        tri_rec *t = rec_at(f, n);
        while (*link != NIL) {
            tri_rec *o = rec_at(f, *link);
            if (left_of(t, o))
                break;
            link = &o->h.next;
        }
        const uint16_t after = t->h.next;
        t->h.next = *link;
        *link = n;
        link = &t->h.next;
        n = after;
    }
}

/* Every polygon whose top row is this one (drawn-list entries first..end - 1: frame.h, bucket),
 * in one call a row rather than one a polygon (the teapot's frame takes 1,907 of them): the
 * mode's body inlined into its loop. */
static inline __attribute__((always_inline)) void activate_all(frame *f, int32_t row, uint32_t first, uint32_t end,
                                                               shade_shading mode, shade_format fmt)
{
    for (uint32_t j = first; j < end; j++)
        activate(f, shade__list_get(f, j), row, mode, fmt);
}

/* Gouraud's RGB565 frame in a body of its own, whose vertices' colours (frame.h,
 * shade__vertex_attrs_in) take the format as a constant: the teapot's frame 3,787,011 ->
 * 3,775,379 instructions. */
void shade__activate_row(frame *f, int32_t row, uint32_t first, uint32_t end)
{
    switch (f->s->shading) {
    case SHADE_FLAT: activate_all(f, row, first, end, SHADE_FLAT, f->format); break;
    case SHADE_GOURAUD:
        if (f->format == SHADE_RGB565)
            activate_all(f, row, first, end, SHADE_GOURAUD, SHADE_RGB565);
        else
            activate_all(f, row, first, end, SHADE_GOURAUD, f->format);
        break;
    default: activate_all(f, row, first, end, SHADE_PHONG, f->format); break;
    }
}

/* Takes n-gon i, whose number *link holds, out of its list, and it and its edges back to the
 * pool. (A triangle's or a tiny one's record leaves where the rows walk them, span.c.) */
void shade__retire_ngon(frame *f, uint16_t *link, uint16_t i)
{
    ngon_rec *g = rec_at(f, i);
    for (uint16_t e = g->edges; e != NIL;) {
        rec_head *h = rec_at(f, e);
        const uint16_t next = h->next;
        rec_give(f, h, e);
        e = next;
    }
    rec_unlink(f, link, &g->h, i);
}

void shade__pool_init(frame *f, uint32_t count)
{
    for (uint32_t i = 0; i < count; i++)
        ((rec_head *)rec_at(f, (uint16_t)i))->next = (uint16_t)(i + 1 < count ? i + 1 : NIL);
    f->free_rec = count ? 0 : NIL;
    f->head_rec = NIL;
    f->head_tiny = NIL;
    f->head_ngon = NIL;
    f->head_new = NIL;
    f->last_insert = NIL;
}
