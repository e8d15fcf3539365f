/* work.c - the work area: what it holds, how big it is, where each part lies.
 *
 * In order: the objects' per-frame state, the vertex cache (6 bytes a vertex, and 4 more for
 * Gouraud's colour or 6 for Phong's normal: frame.h), the bucket
 * heads (one per row), the bucket links (one per polygon: 2 bytes below 65535 polygons), the
 * depth row, the pixel row, and the pool of active records. The pool doubles as the per-row
 * record counts of the polygon pass, which are done with before the first record exists.
 */
#include "frame.h"

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

unsigned shade__attrs_for(shade_shading m)
{
    return m == SHADE_GOURAUD ? 3u : m == SHADE_PHONG ? 6u : 0u;
}

/* One size for all three kinds of record, so that one free list serves them. */
size_t shade__rec_stride(shade_shading m)
{
    const size_t n = shade__attrs_for(m);
    const size_t tri = sizeof(tri_rec) + 3 * sizeof(int32_t) * n;
    const size_t edge = sizeof(nedge_rec) + 2 * sizeof(int32_t) * n;
    const size_t big = tri > edge ? tri : edge;
    return align8(big > sizeof(ngon_rec) ? big : sizeof(ngon_rec));
}

static int wide_links(uint32_t polygons) { return polygons >= 0xFFFFu; }

/* The vertex cache's second array, per vertex (frame.h). */
static size_t vattr_bytes(shade_shading m)
{
    return m == SHADE_GOURAUD ? sizeof(uint32_t) : m == SHADE_PHONG ? sizeof(shade_vec3_q14) : 0u;
}

size_t shade__fixed_bytes(const shade_work_dims *d)
{
    return align8(sizeof(objstate) * d->objects) + align8(sizeof(vcache) * d->vertices) +
           align8(vattr_bytes(d->shading) * d->vertices) +
           align8(sizeof(int32_t) * (d->height + 1u)) +
           align8((wide_links(d->polygons) ? 4u : 2u) * (size_t)d->polygons) +
           align8(sizeof(uint32_t) * d->width) + align8((size_t)shade_format_bytes(d->format) * d->width);
}

size_t shade__pool_bytes(const shade_work_dims *d)
{
    const size_t recs = shade__rec_stride(d->shading) * d->edges;
    const size_t counts = align8(sizeof(int32_t) * (d->height + 1u));
    return recs > counts ? recs : counts;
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
    d->vertices = d->polygons = d->edges = 0;
    d->objects = s->object_count;
    d->shading = s->shading;
    for (uint8_t i = 0; i < s->object_count; i++) {
        const shade_mesh *m = s->objects[i].mesh;
        d->vertices += m->vertex_count;
        d->polygons += m->polygon_count;
        /* worst case: every polygon active at once, clipped to its most vertices */
        for (uint32_t p = 0; p < m->polygon_count; p++)
            d->edges += shade_mesh_poly_count(m, p) + 6u;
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
    f->bucket_head = (int32_t *)(void *)w;
    w += align8(sizeof(int32_t) * (d->height + 1u));
    f->wide_links = wide_links(d->polygons);
    f->bucket_next = w;
    w += align8((f->wide_links ? 4u : 2u) * (size_t)d->polygons);
    f->zrow = (uint32_t *)(void *)w;
    w += align8(sizeof(uint32_t) * d->width);
    f->row = w;
    w += align8((size_t)f->bpp * d->width);
    f->pool = w;
    f->rec_delta = (int32_t *)(void *)w;
    f->rec_stride = shade__rec_stride(d->shading);
    const size_t cap = (work_bytes - shade__fixed_bytes(d)) / f->rec_stride;
    f->rec_capacity = cap > NIL - 1u ? NIL - 1u : (uint32_t)cap;
}

/* The polygon after g in its bucket, or -1. */
int32_t shade__next_polygon(const frame *f, uint32_t g)
{
    if (f->wide_links) {
        const uint32_t v = ((const uint32_t *)f->bucket_next)[g];
        return v == UINT32_MAX ? -1 : (int32_t)v;
    }
    const uint16_t v = ((const uint16_t *)f->bucket_next)[g];
    return v == 0xFFFFu ? -1 : (int32_t)v;
}

void shade__set_next_polygon(frame *f, uint32_t g, int32_t next) /* next: a polygon, or -1 */
{
    if (f->wide_links)
        ((uint32_t *)f->bucket_next)[g] = (uint32_t)next;
    else
        ((uint16_t *)f->bucket_next)[g] = (uint16_t)next;
}
