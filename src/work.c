/* work.c - the work area: what it holds, how big it is, where each part lies.
 *
 * In order: the objects' per-frame state; the vertex cache (6 bytes a vertex, and 4 more for
 * Gouraud's colour or 6 for Phong's normal: frame.h); a bit a polygon (frame.h, facing); the
 * starts of the drawn list's keys, two a row and one for its end (frame.h, bucket); the depth
 * row and the pixel row, which during the polygon pass hold its per-row record counts instead
 * (frame.h, rec_delta); and the pool. The pool holds the drawn list, then the active records.
 * The drawn list is filled in the polygon pass with each drawn polygon and its key, 4 bytes (8
 * for 65535 polygons or more), then sorted by key and packed to the polygon alone, 2 bytes
 * (4), so that the records start after it: a
 * polygon that is culled or covers no pixel costs nothing here (about half of a closed mesh).
 */
#include "frame.h"

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

static int wide_links(uint32_t polygons) { return polygons >= 0xFFFFu; }

/* The vertex cache's second array, per vertex (frame.h). */
static size_t vattr_bytes(shade_shading m)
{
    return m == SHADE_GOURAUD ? sizeof(uint32_t) : m == SHADE_PHONG ? sizeof(shade_vec3_q14) : 0u;
}

/* A drawn-list entry during the polygon pass (polygon, key), and after it (polygon); a list
 * index (frame.h, bucket) is as wide as the second. */
static size_t entry_bytes(uint32_t polygons) { return wide_links(polygons) ? 8u : 4u; }
static size_t index_bytes(uint32_t polygons) { return wide_links(polygons) ? 4u : 2u; }

/* The drawn list's key starts (frame.h, bucket): two a row and one for the end, list indices. */
static size_t bucket_bytes(const shade_work_dims *d)
{
    return align8(index_bytes(d->polygons) * (2u * d->height + 1u));
}

/* The depth and pixel rows, which the polygon pass's per-row counts share (and the list sort's
 * cursors after them). */
static size_t rows_bytes(const shade_work_dims *d)
{
    const size_t rows = align8(sizeof(uint32_t) * d->width) + align8((size_t)shade_format_bytes(d->format) * d->width);
    const size_t deltas = align8(sizeof(int32_t) * (d->height + 1u));
    const size_t cursors = bucket_bytes(d); /* list_sort's, one a key */
    const size_t counts = deltas > cursors ? deltas : cursors;
    return rows > counts ? rows : counts;
}

/* The facing bits (frame.h): each object's from a word of its own. */
static size_t facing_bytes(const shade_work_dims *d)
{
    return align8(sizeof(uint32_t) * (((size_t)d->polygons + 31u * d->objects) / 32u));
}

size_t shade__fixed_bytes(const shade_work_dims *d)
{
    return align8(sizeof(objstate) * d->objects) + align8(sizeof(vcache) * d->vertices) +
           align8(vattr_bytes(d->shading) * d->vertices) + facing_bytes(d) +
           bucket_bytes(d) + rows_bytes(d);
}

size_t shade__list_bytes(const shade_work_dims *d)
{
    return align8(index_bytes(d->polygons) * (size_t)d->drawn);
}

size_t shade__pool_bytes(const shade_work_dims *d)
{
    const size_t pass = entry_bytes(d->polygons) * (size_t)d->drawn;
    /* the packed list, aligned for the records after it; with no records (every drawn polygon
     * a tiny one on one row: frame.h, bucket) it lies within the pass's entries */
    const size_t rows = d->edges ? shade__list_bytes(d) + shade__rec_stride(d->shading) * d->edges : 0;
    return pass > rows ? pass : rows;
}

size_t shade_work_size(const shade_work_dims *d)
{
    return shade__fixed_bytes(d) + shade__pool_bytes(d);
}

void shade_scene_dims(const shade_scene *s, uint16_t width, uint16_t height, shade_format format,
                      shade_work_dims *d)
{
    d->width = width;
    d->height = height;
    d->format = format;
    d->vertices = d->polygons = d->edges = d->drawn = 0;
    d->objects = s->object_count;
    d->shading = s->shading;
    for (uint8_t i = 0; i < s->object_count; i++) {
        const shade_mesh *m = s->objects[i].mesh;
        d->vertices += m->vertex_count;
        d->polygons += m->polygon_count;
        d->drawn += m->polygon_count;
        /* worst case: every polygon active at once, clipped to its most vertices */
        if (!m->poly_start)
            d->edges += m->polygon_count * (m->poly_size + 6u);
        else /* poly_start[] runs from 0 to the index count */
            d->edges += m->poly_start[m->polygon_count] - m->poly_start[0] + 6u * m->polygon_count;
    }
}

void shade__layout(frame *f, const shade_work_dims *d, void *work, size_t work_bytes)
{
    uint8_t *w = work;
    f->obj = (objstate *)(void *)w;
    w += align8(sizeof(objstate) * d->objects);
    f->vc = (vcache *)(void *)w;
    w += align8(sizeof(vcache) * d->vertices);
    f->vc_rgb = d->shading == SHADE_GOURAUD ? (uint32_t *)(void *)w : NULL;
    f->vc_n = d->shading == SHADE_PHONG ? (shade_vec3_q14 *)(void *)w : NULL;
    w += align8(vattr_bytes(d->shading) * d->vertices);
    f->facing = (uint32_t *)(void *)w;
    w += facing_bytes(d);
    f->bucket = w;
    w += bucket_bytes(d);
    f->zrow = (uint32_t *)(void *)w;
    f->rec_delta = (int32_t *)(void *)w;
    f->row = w + align8(sizeof(uint32_t) * d->width);
    w += rows_bytes(d);
    f->wide_links = wide_links(d->polygons);
    f->list = w;
    f->list_room = (uint32_t)((work_bytes - shade__fixed_bytes(d)) / entry_bytes(d->polygons));
    f->work_end = (uint8_t *)work + work_bytes;
    f->rec_stride = shade__rec_stride(d->shading);
    f->pool = NULL;
    f->rec_capacity = 0;
}

void shade__layout_pool(frame *f, const shade_work_dims *d)
{
    /* by sizes, so that no pointer is formed past the work area's end */
    const size_t avail = (size_t)(f->work_end - f->list), list = shade__list_bytes(d);
    const size_t room = list < avail ? avail - list : 0u;
    f->pool = list < avail ? f->list + list : f->work_end;
    const size_t cap = room / f->rec_stride;
    f->rec_capacity = cap > NIL - 1u ? NIL - 1u : (uint32_t)cap;
}

/* Sorts the drawn list's n entries by their key (2 top + direct: frame.h, bucket) in place,
 * from the per-key counts in the bucket, with `cursor` (2 h + 1 indices) to work in: each
 * key's next free place. Each entry not yet in its key's place is carried along the chain of
 * entries it displaces, each of them put straight into its own key's place, until one belongs
 * where the chain began (a cycle sort by keys, as an American flag sort does it: one pass, one
 * store per entry, no extra memory; the order within a key is not the mesh's, which draws the
 * same pixels). Then packs the entries to their polygons and leaves the bucket's k the first
 * entry of key k (and 2 h's, n). Written once per index width. */
#define LIST_SORT(T)                                                                              \
    do {                                                                                          \
        T *e = (T *)(void *)f->list, *bs = (T *)f->bucket, *cur = (T *)cursor;                   \
        uint32_t sum = 0;                                                                         \
        for (uint32_t k = 0; k <= 2u * f->h; k++) {                                               \
            const uint32_t c = bs[k];                                                             \
            bs[k] = cur[k] = (T)sum;                                                              \
            sum += c;                                                                             \
        }                                                                                         \
        for (uint32_t y = 0; y < 2u * f->h; y++)                                                  \
            for (uint32_t i = cur[y]; i < bs[y + 1]; i = ++cur[y]) {                              \
                T g = e[2 * i], b = e[2 * i + 1];                                                 \
                while (b != y) {                                                                  \
                    const uint32_t j = cur[b]++;                                                  \
                    const T g2 = e[2 * j], b2 = e[2 * j + 1];                                     \
                    e[2 * j] = g, e[2 * j + 1] = b;                                               \
                    g = g2, b = b2;                                                               \
                }                                                                                 \
                e[2 * i] = g, e[2 * i + 1] = b;                                                   \
            }                                                                                     \
        for (uint32_t i = 0; i < n; i++) /* packed in place: entry i's polygon moves down */      \
            e[i] = e[2 * i];                                                                      \
    } while (0)

void shade__list_sort(frame *f, uint32_t n, void *cursor)
{
    if (f->wide_links)
        LIST_SORT(uint32_t);
    else
        LIST_SORT(uint16_t);
}
