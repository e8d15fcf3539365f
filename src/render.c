/* render.c - the scanline renderer: vertex pass, polygon set-up, active edges, spans.
 *
 * One frame, in the order the data flows:
 *  1. vertex pass: every vertex to eye space, projected to q28_4 screen coordinates with a
 *     q2_30 depth, and lit (Gouraud) or given its eye-space unit normal (Phong). A vertex
 *     outside the near plane or the guard band gets outcode bits instead of a projection.
 *  2. polygon pass: each polygon is assembled (clipped in eye space when it has outcodes),
 *     culled, and filed in a bucket under its top scanline; the active edges each scanline
 *     will hold are counted, so an undersized work area is refused before any row is sent.
 *  3. scanlines, top to bottom: polygons of this row's bucket add their edges (one division
 *     per edge and attribute, here and nowhere else per edge), each polygon's edges that
 *     cross the row are sorted and paired even-odd into spans, each span gets its per-pixel
 *     steps from one reciprocal, the mode's span loop fills it, the edges step by their
 *     constant increments, and the finished row goes to the sink.
 */
#include "scanshade/render.h"
#include "step.h"

#include <string.h> /* memset, memcpy: freestanding C has them */

#define GUARD_PX 8192        /* clip in eye space beyond this distance from the screen centre */
#define MAX_ATTRS 6
#define CLIP_VERTS (SHADE_MAX_POLY_VERTS + 5)
#define NIL 0xFFFFu
#define DEPTH_MIN (1 << 15)  /* vertex depths kept inside [DEPTH_MIN, 2^30 - DEPTH_MIN] so */
#define DEPTH_MAX ((1 << 30) - (1 << 15)) /* stepping never leaves the uint16 depth row range */
#define INTENSITY_MAX (255 * SHADE_ONE_Q16)

enum { CLIP_NEAR = 1, CLIP_LEFT = 2, CLIP_RIGHT = 4, CLIP_BOTTOM = 8, CLIP_TOP = 16 };

/* Per vertex, once a frame: 20 bytes. */
typedef struct vcache {
    int32_t x_q4, y_q4;   /* valid when clip == 0 */
    int32_t depth_q30;
    union {
        uint16_t rgb_q8[3]; /* Gouraud: lit intensity, q8_8 display units */
        int16_t n_q14[3];   /* Phong: unit normal in eye space */
    } a;
    uint8_t clip;
    uint8_t pad;     /* the cache entry stays 20 bytes either way */
} vcache;

/* Per object, once a frame. */
typedef struct objstate {
    int64_t to_eye_q16[3][4];/* view after model: one matrix, scale folded in, and the move */
    shade_mat3 normal_rot;   /* its rotation part, for normals */
    shade_lighting light;
    uint32_t first_vertex;   /* into the vertex cache */
    uint32_t first_polygon;  /* into the bucket links */
} objstate;

/* What every edge of one polygon shares. For a triangle the attributes are a plane in screen
 * space, so the per-pixel step of the span formula is the same on every row: it is found once
 * here (one division per attribute) instead of once per span. */
typedef struct poly_setup {
    uint32_t poly;        /* global polygon number */
    uint8_t object;
    uint8_t planar;       /* a triangle: grad[] and ddepth_dx hold the per-pixel steps */
    uint8_t clamp;        /* some vertex intensity is near 0 or 255: keep spans in range */
    uint32_t flat_rgb;    /* flat: the polygon's colour, 0x00RRGGBB */
    int32_t ddepth_dx;
    int32_t grad[MAX_ATTRS];
} poly_setup;

/* An active edge. attr[] holds nattr values, then their steps per scanline, then (triangles)
 * their steps per pixel: Gouraud r, g, b in q8_16; Phong nx, ny, nz in q2_30, then eye x, y, z
 * in q16_16. */
typedef struct edge {
    int64_t x_q32;       /* edge x at the current row's centre line, pixels, q32_32 */
    int64_t dx_q32;      /* its step per row */
    int32_t depth_q30, ddepth_q30;
    int32_t ddepth_dx;   /* triangles: depth step per pixel */
    uint32_t poly;       /* global polygon number: a new polygon starts a new group */
    uint32_t flat_rgb;   /* flat: the polygon's colour, 0x00RRGGBB */
    int16_t y_first, y_last;
    uint16_t next;
    uint8_t object, planar, clamp;
    int32_t attr[];
} edge;

/* A polygon vertex after assembly (and clipping). */
typedef struct pvert {
    int32_t x_q4, y_q4, depth_q30;
    int32_t a[MAX_ATTRS];
} pvert;

/* An eye-space vertex during clipping. */
typedef struct cvert {
    int64_t e[3]; /* q16_16 */
    int32_t a[MAX_ATTRS];
} cvert;

typedef struct frame {
    const shade_scene *s;
    uint16_t w, h;
    shade_format format;
    unsigned bpp;
    unsigned nattr;
    int64_t guard_kx_q16, guard_ky_q16; /* guard half-widths per unit of -z */
    objstate *obj;
    vcache *vc;
    int32_t *bucket_head;  /* h + 1: first polygon whose top row this is */
    int32_t *edge_delta;   /* h + 1: active edge count change per row (in the edge pool's
                              memory: it is only needed before the first edge exists) */
    void *bucket_next;     /* one link per polygon: uint16 when there are fewer than 65535 */
    int wide_links;
    uint16_t *zrow;        /* q0_16: near / (-z), 0 = nothing */
    uint8_t *row;
    uint8_t *edge_pool;
    size_t edge_stride;
    uint32_t edge_capacity;
    uint16_t free_edge, head_edge, tail_edge;
    shade_stats st;
} frame;

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

static unsigned attrs_for(shade_shading m) { return m == SHADE_GOURAUD ? 3u : m == SHADE_PHONG ? 6u : 0u; }

static size_t edge_stride(shade_shading m) { return align8(sizeof(edge) + 12u * attrs_for(m)); }

static int wide_links(uint32_t polygons) { return polygons >= 0xFFFFu; }

static size_t fixed_bytes(const shade_work_dims *d)
{
    return align8(sizeof(objstate) * d->objects) + align8(sizeof(vcache) * d->vertices) +
           align8(sizeof(int32_t) * (d->height + 1u)) +
           align8((wide_links(d->polygons) ? 4u : 2u) * (size_t)d->polygons) +
           align8(sizeof(uint16_t) * d->width) + align8((size_t)shade_format_bytes(d->format) * d->width);
}

/* The edge pool, which also holds the per-row edge counts of the polygon pass. */
static size_t pool_bytes(const shade_work_dims *d)
{
    const size_t edges = edge_stride(d->shading) * d->edges, counts = align8(sizeof(int32_t) * (d->height + 1u));
    return edges > counts ? edges : counts;
}

size_t shade_work_size(const shade_work_dims *d)
{
    return fixed_bytes(d) + pool_bytes(d);
}

/* The polygon after g in its bucket, or -1. */
static int32_t next_polygon(const frame *f, uint32_t g)
{
    if (f->wide_links) {
        const uint32_t v = ((const uint32_t *)f->bucket_next)[g];
        return v == UINT32_MAX ? -1 : (int32_t)v;
    }
    const uint16_t v = ((const uint16_t *)f->bucket_next)[g];
    return v == 0xFFFFu ? -1 : (int32_t)v;
}

static void set_next_polygon(frame *f, uint32_t g, int32_t next) /* next: a polygon, or -1 */
{
    if (f->wide_links)
        ((uint32_t *)f->bucket_next)[g] = (uint32_t)next;
    else
        ((uint16_t *)f->bucket_next)[g] = (uint16_t)next;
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
        for (uint32_t p = 0; p < m->polygon_count; p++)
            d->edges += shade_mesh_poly_count(m, p) + 5u;
    }
}

const char *shade_status_text(shade_status s)
{
    switch (s) {
    case SHADE_OK: return "ok";
    case SHADE_ERR_ARGS: return "bad argument (NULL pointer, size, camera or light out of range)";
    case SHADE_ERR_MESH: return "invalid mesh (bad polygon size or index out of range)";
    case SHADE_ERR_WORK: return "work area too small for the vertex cache and rows";
    case SHADE_ERR_EDGES: return "work area too small for the active edges (see edges_needed)";
    case SHADE_ERR_SINK: return "the row sink reported an error";
    }
    return "unknown status";
}

/* ---- vertex pass ----------------------------------------------------------------------- */

static uint8_t outcode(const frame *f, const int64_t e[3])
{
    const int64_t depth = -e[2];
    uint8_t c = 0;
    if (depth < f->s->camera.near)
        c |= CLIP_NEAR;
    const int64_t gx = shade_asr64(f->guard_kx_q16 * depth, 16), gy = shade_asr64(f->guard_ky_q16 * depth, 16);
    if (e[0] < -gx) c |= CLIP_LEFT;
    if (e[0] > gx) c |= CLIP_RIGHT;
    if (e[1] < -gy) c |= CLIP_BOTTOM;
    if (e[1] > gy) c |= CLIP_TOP;
    return c;
}

/* Perspective projection of an eye point in front of the near plane and inside the guard
 * band: sx = W/2 + (x / -z) (W/2) / tan_x, sy = H/2 - (y / -z) (H/2) / tan_y, in q28_4,
 * rounded to nearest. */
static void project(const frame *f, const int64_t e[3], int32_t *x_q4, int32_t *y_q4, int32_t *depth_q30)
{
    const shade_camera *c = &f->s->camera;
    const int64_t depth = -e[2];
    const int64_t sx = (int64_t)8 * f->w * SHADE_ONE_Q16, sy = (int64_t)8 * f->h * SHADE_ONE_Q16; /* <= 2^31 */
    /* |e| < 2^32 so each numerator stays under 2^63 */
    *x_q4 = (int32_t)(8 * f->w + shade_div_round(sx * e[0], depth * c->tan_half_x));
    *y_q4 = (int32_t)(8 * f->h - shade_div_round(sy * e[1], depth * c->tan_half_y));
    const int64_t d = ((int64_t)c->near << 30) / depth;
    *depth_q30 = d < DEPTH_MIN ? DEPTH_MIN : d > DEPTH_MAX ? DEPTH_MAX : (int32_t)d;
}

/* Model point to eye space: e = (scale R) p + t with the scale folded into one q16_16 matrix
 * per frame. fold_transform() keeps its elements within +-256 (a rotation times the largest
 * scale), so each sum of products stays under 2^58. */
static void eye_point(const objstate *o, shade_vec3 p, int64_t e[3])
{
    for (int i = 0; i < 3; i++) {
        const int64_t *m = o->to_eye_q16[i];
        const int64_t v = shade_round_shift(m[0] * p.x + m[1] * p.y + m[2] * p.z, 16) + m[3];
        e[i] = shade_sat32(v);
    }
}

static void fold_transform(objstate *o, const shade_transform *t)
{
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            const int64_t v = shade_round_shift((int64_t)t->rot.m[i][j] * t->scale, 16);
            const int64_t lim = INT64_C(256) * SHADE_ONE_Q16;
            o->to_eye_q16[i][j] = v > lim ? lim : v < -lim ? -lim : v;
        }
        o->to_eye_q16[i][3] = i == 0 ? t->move.x : i == 1 ? t->move.y : t->move.z;
    }
}

/* Rotates a unit normal into eye space and renormalises it with the fast reciprocal root. */
static shade_vec3_q14 eye_normal(const shade_mat3 *r, shade_vec3_q14 n)
{
    const shade_vec3 v = {n.x, n.y, n.z};
    const shade_vec3 t = shade_mat3_apply(r, v); /* still q2_14 */
    const int64_t len2 = (int64_t)t.x * t.x + (int64_t)t.y * t.y + (int64_t)t.z * t.z;
    if (len2 > INT64_C(1) << 30) { /* not a rotation: take the slow exact path */
        shade_vec3_q14 o;
        shade_unit_q14(t.x, t.y, t.z, &o);
        return o;
    }
    const int64_t k = shade_rsqrt_q28((uint32_t)len2); /* q16_16 */
    const shade_vec3_q14 o = {(int16_t)shade_round_shift(t.x * k, 16),
                              (int16_t)shade_round_shift(t.y * k, 16),
                              (int16_t)shade_round_shift(t.z * k, 16)};
    return o;
}

static void vertex_pass(frame *f)
{
    const shade_scene *s = f->s;
    for (uint8_t i = 0; i < s->object_count; i++) {
        const objstate *o = &f->obj[i];
        const shade_mesh *m = s->objects[i].mesh;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            vcache *c = &f->vc[o->first_vertex + v];
            int64_t e[3];
            eye_point(o, m->positions[v], e);
            c->clip = outcode(f, e);
            if (c->clip == 0)
                project(f, e, &c->x_q4, &c->y_q4, &c->depth_q30);
            else
                c->x_q4 = c->y_q4 = c->depth_q30 = 0;
            if (s->shading == SHADE_FLAT)
                continue;
            const shade_vec3_q14 n = eye_normal(&o->normal_rot, m->normals[v]);
            if (s->shading == SHADE_GOURAUD) {
                const shade_vec3 p = {(int32_t)e[0], (int32_t)e[1], (int32_t)e[2]};
                const shade_vec3 n16 = {4 * n.x, 4 * n.y, 4 * n.z};
                int32_t rgb[3];
                shade_illuminate(&o->light, n16, p, rgb);
                for (int k = 0; k < 3; k++)
                    c->a.rgb_q8[k] = (uint16_t)((rgb[k] + 128) >> 8);
            } else {
                c->a.n_q14[0] = n.x;
                c->a.n_q14[1] = n.y;
                c->a.n_q14[2] = n.z;
            }
        }
    }
}

/* ---- polygon assembly and clipping ----------------------------------------------------- */

static int64_t clip_distance(const frame *f, const int64_t e[3], uint8_t plane)
{
    const int64_t depth = -e[2];
    switch (plane) {
    case CLIP_NEAR: return depth - f->s->camera.near;
    case CLIP_LEFT: return e[0] + shade_asr64(f->guard_kx_q16 * depth, 16);
    case CLIP_RIGHT: return shade_asr64(f->guard_kx_q16 * depth, 16) - e[0];
    case CLIP_BOTTOM: return e[1] + shade_asr64(f->guard_ky_q16 * depth, 16);
    default: return shade_asr64(f->guard_ky_q16 * depth, 16) - e[1];
    }
}

/* Sutherland-Hodgman against one plane. The cut point is always computed from the inside
 * vertex towards the outside one, so two polygons sharing an edge cut it identically. */
static unsigned clip_plane(const frame *f, const cvert *in, unsigned n, cvert *out, uint8_t plane, unsigned na)
{
    unsigned m = 0;
    for (unsigned i = 0; i < n; i++) {
        const cvert *a = &in[i], *b = &in[(i + 1) % n];
        int64_t da = clip_distance(f, a->e, plane), db = clip_distance(f, b->e, plane);
        if (da >= 0)
            out[m++] = *a;
        if ((da >= 0) == (db >= 0))
            continue;
        const cvert *pin = da >= 0 ? a : b, *pout = da >= 0 ? b : a;
        int64_t din = da >= 0 ? da : db, dout = da >= 0 ? db : da; /* din >= 0 > dout */
        while (din > (INT64_C(1) << 31) || dout < -(INT64_C(1) << 31)) {
            din = shade_asr64(din, 1);
            dout = shade_asr64(dout, 1);
        }
        const int64_t t_q30 = (din << 30) / (din - dout); /* in [0, 2^30] */
        cvert *c = &out[m++];
        for (int k = 0; k < 3; k++)
            c->e[k] = pin->e[k] + shade_asr64((pout->e[k] - pin->e[k]) * t_q30, 30);
        for (unsigned k = 0; k < na; k++)
            c->a[k] = (int32_t)(pin->a[k] + shade_asr64(((int64_t)pout->a[k] - pin->a[k]) * t_q30, 30));
    }
    return m;
}

/* Attributes of mesh vertex v of object o, in the formats edges step. */
static void vertex_attrs(const frame *f, const objstate *o, const shade_mesh *m, uint32_t v, int32_t *a)
{
    const vcache *c = &f->vc[o->first_vertex + v];
    if (f->s->shading == SHADE_GOURAUD) {
        for (int k = 0; k < 3; k++)
            a[k] = (int32_t)c->a.rgb_q8[k] * 256;
    } else if (f->s->shading == SHADE_PHONG) {
        for (int k = 0; k < 3; k++)
            a[k] = (int32_t)c->a.n_q14[k] * 65536;
        if (o->light.has_point) {
            int64_t e[3];
            eye_point(o, m->positions[v], e);
            for (int k = 0; k < 3; k++)
                a[3 + k] = (int32_t)e[k];
        } else {
            a[3] = a[4] = a[5] = 0;
        }
    }
}

enum { BUILD_DRAW, BUILD_CULLED, BUILD_SKIPPED };

/* Assembles polygon p of object oi into screen vertices, with their attributes when
 * with_attrs (the polygon pass needs only positions). Returns BUILD_DRAW with *n set, or why
 * it is not drawn. *clipped says whether it went through the clipper. */
static int build_polygon(const frame *f, uint8_t oi, uint32_t p, int with_attrs, pvert *pv, unsigned *n,
                         int *clipped)
{
    const objstate *o = &f->obj[oi];
    const shade_mesh *m = f->s->objects[oi].mesh;
    const uint32_t first = shade_mesh_poly_first(m, p), count = shade_mesh_poly_count(m, p);
    uint8_t any = 0, all = 0xFF;
    for (uint32_t k = 0; k < count; k++) {
        const uint8_t c = f->vc[o->first_vertex + m->indices[first + k]].clip;
        any |= c;
        all &= c;
    }
    *clipped = 0;
    if (all)
        return BUILD_SKIPPED; /* wholly outside one plane */
    if (!any) {
        for (uint32_t k = 0; k < count; k++) {
            const uint32_t v = m->indices[first + k];
            const vcache *c = &f->vc[o->first_vertex + v];
            pv[k].x_q4 = c->x_q4;
            pv[k].y_q4 = c->y_q4;
            pv[k].depth_q30 = c->depth_q30;
            if (with_attrs)
                vertex_attrs(f, o, m, v, pv[k].a);
        }
        *n = count;
    } else {
        cvert buf[2][CLIP_VERTS];
        unsigned cn = count, cur = 0;
        for (uint32_t k = 0; k < count; k++) {
            const uint32_t v = m->indices[first + k];
            eye_point(o, m->positions[v], buf[0][k].e);
            if (with_attrs)
                vertex_attrs(f, o, m, v, buf[0][k].a);
        }
        for (uint8_t plane = CLIP_NEAR; plane <= CLIP_TOP && cn >= 3; plane = (uint8_t)(plane << 1)) {
            if (!(any & plane))
                continue;
            cn = clip_plane(f, buf[cur], cn, buf[cur ^ 1u], plane, with_attrs ? f->nattr : 0);
            cur ^= 1u;
        }
        if (cn < 3)
            return BUILD_SKIPPED;
        for (unsigned k = 0; k < cn; k++) {
            project(f, buf[cur][k].e, &pv[k].x_q4, &pv[k].y_q4, &pv[k].depth_q30);
            for (unsigned a = 0; with_attrs && a < f->nattr; a++)
                pv[k].a[a] = buf[cur][k].a[a];
        }
        *n = cn;
        *clipped = 1;
    }
    /* Twice the signed screen area (y runs down, so front faces come out negative). */
    int64_t area2 = 0;
    int32_t minx = INT32_MAX, maxx = INT32_MIN;
    for (unsigned k = 0; k < *n; k++) {
        const pvert *a = &pv[k], *b = &pv[(k + 1) % *n];
        area2 += (int64_t)a->x_q4 * b->y_q4 - (int64_t)b->x_q4 * a->y_q4;
        minx = a->x_q4 < minx ? a->x_q4 : minx;
        maxx = a->x_q4 > maxx ? a->x_q4 : maxx;
    }
    if (area2 == 0 || maxx <= 8 || minx > 16 * f->w - 8)
        return BUILD_SKIPPED;
    if (area2 > 0 && !(f->s->flags & SHADE_NO_CULL))
        return BUILD_CULLED;
    return BUILD_DRAW;
}

/* ceil(a / 16) for any sign */
static int32_t ceil16(int32_t a) { return -shade_asr(-a, 4); }

/* Rows whose centre line (16 y + 8 in q28_4) the edge from ya to yb (ya < yb) crosses,
 * top inclusive and bottom exclusive, clamped to the frame. Returns 0 if none. */
static int edge_rows(const frame *f, int32_t ya, int32_t yb, int32_t *first, int32_t *last)
{
    int32_t r0 = ceil16(ya - 8), r1 = ceil16(yb - 8) - 1;
    if (r0 < 0)
        r0 = 0;
    if (r1 > f->h - 1)
        r1 = f->h - 1;
    *first = r0;
    *last = r1;
    return r0 <= r1;
}

/* ---- active edges ---------------------------------------------------------------------- */

static edge *edge_at(const frame *f, uint16_t i) { return (edge *)(void *)(f->edge_pool + f->edge_stride * i); }

static void add_edge(frame *f, const pvert *a, const pvert *b, int32_t y_first, int32_t y_last,
                     const poly_setup *ps)
{
    const uint16_t i = f->free_edge; /* the polygon pass guaranteed room */
    edge *e = edge_at(f, i);
    f->free_edge = e->next;
    const int32_t dy = b->y_q4 - a->y_q4;                  /* > 0, q28_4 */
    const int32_t yoff = 16 * y_first + 8 - a->y_q4;        /* from a to this row's centre */
    e->dx_q32 = step_x_delta(a->x_q4, b->x_q4, dy);
    e->x_q32 = step_x_start(a->x_q4, e->dx_q32, yoff);
    /* The textbook's dI = (I2 - I1) / (y2 - y1) per scanline, one division per attribute. */
    e->ddepth_q30 = step_edge_delta(a->depth_q30, b->depth_q30, dy);
    e->depth_q30 = step_edge_start(a->depth_q30, e->ddepth_q30, yoff);
    for (unsigned k = 0; k < f->nattr; k++) {
        e->attr[f->nattr + k] = step_edge_delta(a->a[k], b->a[k], dy);
        e->attr[k] = step_edge_start(a->a[k], e->attr[f->nattr + k], yoff);
    }
    for (unsigned k = 0; k < f->nattr; k++)
        e->attr[2 * f->nattr + k] = ps->grad[k];
    e->ddepth_dx = ps->ddepth_dx;
    e->poly = ps->poly;
    e->object = ps->object;
    e->planar = ps->planar;
    e->clamp = ps->clamp;
    e->flat_rgb = ps->flat_rgb;
    e->y_first = (int16_t)y_first;
    e->y_last = (int16_t)y_last;
    e->next = NIL;
    if (f->head_edge == NIL)
        f->head_edge = i;
    else
        edge_at(f, f->tail_edge)->next = i;
    f->tail_edge = i;
}

static uint32_t flat_colour(const frame *f, uint8_t oi, uint32_t p)
{
    const objstate *o = &f->obj[oi];
    const shade_mesh *m = f->s->objects[oi].mesh;
    shade_vec3_q14 n;
    shade_face_normal(m, p, &n);
    n = eye_normal(&o->normal_rot, n);
    int64_t e[3];
    eye_point(o, m->positions[m->indices[shade_mesh_poly_first(m, p)]], e);
    const shade_vec3 pt = {(int32_t)e[0], (int32_t)e[1], (int32_t)e[2]};
    const shade_vec3 n16 = {4 * n.x, 4 * n.y, 4 * n.z};
    int32_t rgb[3];
    shade_illuminate(&o->light, n16, pt, rgb);
    const uint32_t r = (uint32_t)(rgb[0] + 32768) >> 16, g = (uint32_t)(rgb[1] + 32768) >> 16,
                   b = (uint32_t)(rgb[2] + 32768) >> 16;
    return r << 16 | g << 8 | b;
}

static void activate(frame *f, uint32_t g)
{
    uint8_t oi = 0;
    while (oi + 1 < f->s->object_count && g >= f->obj[oi + 1].first_polygon)
        oi++;
    const uint32_t p = g - f->obj[oi].first_polygon;
    pvert pv[CLIP_VERTS];
    unsigned n;
    int clipped;
    if (build_polygon(f, oi, p, 1, pv, &n, &clipped) != BUILD_DRAW)
        return; /* cannot happen: the polygon pass filed only drawable polygons */
    poly_setup ps;
    ps.poly = g;
    ps.object = oi;
    ps.flat_rgb = f->s->shading == SHADE_FLAT ? flat_colour(f, oi, p) : 0;
    ps.planar = n == 3;
    ps.ddepth_dx = 0;
    for (unsigned k = 0; k < MAX_ATTRS; k++)
        ps.grad[k] = 0;
    if (ps.planar) {
        /* dA/dx of the plane through the three vertices, per pixel (16 q28_4 units) */
        const int64_t x1 = pv[1].x_q4 - pv[0].x_q4, y1 = pv[1].y_q4 - pv[0].y_q4;
        const int64_t x2 = pv[2].x_q4 - pv[0].x_q4, y2 = pv[2].y_q4 - pv[0].y_q4;
        int64_t den = x1 * y2 - x2 * y1; /* twice the area, never 0 here */
        const int64_t sign = den < 0 ? -1 : 1;
        den *= sign;
        const int64_t dd = sign * (((int64_t)pv[1].depth_q30 - pv[0].depth_q30) * y2 -
                                   ((int64_t)pv[2].depth_q30 - pv[0].depth_q30) * y1);
        ps.ddepth_dx = shade_sat32(shade_div_round(dd * 16, den));
        for (unsigned k = 0; k < f->nattr; k++) {
            const int64_t num = sign * (((int64_t)pv[1].a[k] - pv[0].a[k]) * y2 -
                                        ((int64_t)pv[2].a[k] - pv[0].a[k]) * y1);
            ps.grad[k] = shade_sat32(shade_div_round(num * 16, den));
        }
    }
    /* Spans stay inside [0, 255] by themselves unless a vertex is within the stepping error
     * (at most 2^12 units of q8_16) of either end. */
    ps.clamp = 0;
    for (unsigned k = 0; k < n && f->s->shading == SHADE_GOURAUD; k++)
        for (unsigned c = 0; c < 3; c++)
            ps.clamp |= pv[k].a[c] < (1 << 13) || pv[k].a[c] > INTENSITY_MAX - (1 << 13);
    for (unsigned k = 0; k < n; k++) {
        const pvert *a = &pv[k], *b = &pv[(k + 1) % n];
        if (a->y_q4 == b->y_q4)
            continue;
        const pvert *top = a->y_q4 < b->y_q4 ? a : b, *bot = a->y_q4 < b->y_q4 ? b : a;
        int32_t y0, y1;
        if (edge_rows(f, top->y_q4, bot->y_q4, &y0, &y1))
            add_edge(f, top, bot, y0, y1, &ps);
    }
}

/* ---- spans ----------------------------------------------------------------------------- */

typedef struct span {
    int32_t x, n;          /* first pixel and pixel count, inside the row */
    int32_t depth, ddepth; /* q2_30 at the first pixel centre, step per pixel */
    int32_t a[MAX_ATTRS], da[MAX_ATTRS];
    const edge *left;
} span;

/* Keeps a stepped intensity inside [0, INTENSITY_MAX] at both ends of the span, so no pixel
 * between can leave it either (rounding can push an end a few units out). */
static void keep_in_range(int32_t *a, int32_t *da, int32_t n)
{
    const int64_t end = (int64_t)*a + (int64_t)*da * (n - 1);
    if (*a >= 0 && *a <= INTENSITY_MAX && end >= 0 && end <= INTENSITY_MAX)
        return;
    const int64_t a0 = *a < 0 ? 0 : *a > INTENSITY_MAX ? INTENSITY_MAX : *a;
    const int64_t a1 = end < 0 ? 0 : end > INTENSITY_MAX ? INTENSITY_MAX : end;
    *a = (int32_t)a0;
    *da = n > 1 ? (int32_t)((a1 - a0) / (n - 1)) : 0; /* rare: only when an end strayed */
}

static inline __attribute__((always_inline)) void
flat_loop(uint8_t *px, uint16_t *z, int32_t n, uint32_t depth, uint32_t ddepth, uint32_t rgb,
          shade_format fmt, unsigned bpp, uint32_t *covered)
{
    uint8_t c[3];
    shade_pack_pixel(c, fmt, rgb >> 16, (rgb >> 8) & 0xFFu, rgb & 0xFFu);
    uint32_t fresh = 0;
    for (int32_t i = 0; i < n; i++, depth += ddepth) {
        const uint16_t d = (uint16_t)(depth >> 14);
        if (d > z[i]) {
            fresh += z[i] == 0;
            z[i] = d;
            for (unsigned k = 0; k < bpp; k++)
                px[(unsigned)i * bpp + k] = c[k];
        }
    }
    *covered += fresh;
}

static void span_flat(frame *f, const span *sp)
{
    uint8_t *px = f->row + (size_t)sp->x * f->bpp;
    uint16_t *z = f->zrow + sp->x;
    switch (f->format) {
    case SHADE_GRAY8: flat_loop(px, z, sp->n, (uint32_t)sp->depth, (uint32_t)sp->ddepth, sp->left->flat_rgb, SHADE_GRAY8, 1, &f->st.pixels_covered); break;
    case SHADE_RGB565: flat_loop(px, z, sp->n, (uint32_t)sp->depth, (uint32_t)sp->ddepth, sp->left->flat_rgb, SHADE_RGB565, 2, &f->st.pixels_covered); break;
    default: flat_loop(px, z, sp->n, (uint32_t)sp->depth, (uint32_t)sp->ddepth, sp->left->flat_rgb, SHADE_RGB888, 3, &f->st.pixels_covered); break;
    }
}

/* Gouraud: I_p steps by the constant (I_b - I_a) / (x_b - x_a) per pixel. Everything the loop
 * reads is in locals, since stores through a byte pointer could alias anything else. */
static inline __attribute__((always_inline)) void
gouraud_loop(uint8_t *px, uint16_t *z, const span *sp, shade_format fmt, unsigned bpp, uint32_t *covered)
{
    const int32_t n = sp->n;
    /* Depth and intensities step in wrapping unsigned arithmetic: inside the span they stay in
     * range, and the step past the last pixel may leave it without anything being undefined. */
    const uint32_t ddepth = (uint32_t)sp->ddepth;
    uint32_t depth = (uint32_t)sp->depth;
    /* Half an output step added once, so that >> 16 rounds to nearest. */
    uint32_t r = (uint32_t)sp->a[0] + 32768u, g = (uint32_t)sp->a[1] + 32768u, b = (uint32_t)sp->a[2] + 32768u;
    const uint32_t dr = (uint32_t)sp->da[0], dg = (uint32_t)sp->da[1], db = (uint32_t)sp->da[2];
    uint32_t fresh = 0;
    for (int32_t i = 0; i < n; i++) {
        const uint16_t d = (uint16_t)(depth >> 14);
        if (d > z[i]) {
            fresh += z[i] == 0;
            z[i] = d;
            if (fmt == SHADE_RGB565) { /* straight from q8_16: the top 5, 6, 5 bits */
                const uint32_t v = ((r >> 8) & 0xF800u) | ((g >> 13) & 0x07E0u) | (b >> 19);
                px[2 * i] = (uint8_t)(v >> 8);
                px[2 * i + 1] = (uint8_t)v;
            } else {
                shade_pack_pixel(px + (unsigned)i * bpp, fmt, r >> 16, g >> 16, b >> 16);
            }
        }
        depth += ddepth;
        r += dr;
        g += dg;
        b += db;
    }
    *covered += fresh;
}

static void span_gouraud(frame *f, const span *sp)
{
    uint8_t *px = f->row + (size_t)sp->x * f->bpp;
    uint16_t *z = f->zrow + sp->x;
    switch (f->format) {
    case SHADE_GRAY8: gouraud_loop(px, z, sp, SHADE_GRAY8, 1, &f->st.pixels_covered); break;
    case SHADE_RGB565: gouraud_loop(px, z, sp, SHADE_RGB565, 2, &f->st.pixels_covered); break;
    default: gouraud_loop(px, z, sp, SHADE_RGB888, 3, &f->st.pixels_covered); break;
    }
}

/* Phong: the normal steps like Gouraud's intensity, is renormalised, and lit, per pixel. The
 * eye position steps along too only when a point light or a local viewer needs it. Everything
 * the loop reads is in locals (stores through a byte pointer could alias anything else). */
static inline __attribute__((always_inline)) void
phong_loop(uint8_t *px, uint16_t *z, const span *sp, const shade_lighting *light, shade_format fmt, unsigned bpp,
           uint32_t *covered)
{
    const int32_t n = sp->n;
    const int with_pos = light->has_point;
    uint32_t depth = (uint32_t)sp->depth;
    const uint32_t ddepth = (uint32_t)sp->ddepth;
    uint32_t ax = (uint32_t)sp->a[0], ay = (uint32_t)sp->a[1], az = (uint32_t)sp->a[2];
    const uint32_t dx = (uint32_t)sp->da[0], dy = (uint32_t)sp->da[1], dz = (uint32_t)sp->da[2];
    uint32_t px3 = (uint32_t)sp->a[3], py3 = (uint32_t)sp->a[4], pz3 = (uint32_t)sp->a[5];
    const uint32_t dpx = (uint32_t)sp->da[3], dpy = (uint32_t)sp->da[4], dpz = (uint32_t)sp->da[5];
    uint32_t fresh = 0;
    for (int32_t i = 0; i < n; i++) {
        const uint16_t d = (uint16_t)(depth >> 14);
        if (d > z[i]) {
            fresh += z[i] == 0;
            z[i] = d;
            /* q2_30 -> q16_16, then unit length by the reciprocal root of |n|^2 */
            const int32_t nx = shade_asr((int32_t)ax + 8192, 14), ny = shade_asr((int32_t)ay + 8192, 14),
                          nz = shade_asr((int32_t)az + 8192, 14);
            const uint64_t len2 = (uint64_t)((int64_t)nx * nx + (int64_t)ny * ny + (int64_t)nz * nz);
            const int64_t k = shade_rsqrt_q28((uint32_t)(len2 >> 4)); /* |n| <= 1: fits */
            const shade_vec3 nn = {(int32_t)shade_round_shift(nx * k, 16), (int32_t)shade_round_shift(ny * k, 16),
                                   (int32_t)shade_round_shift(nz * k, 16)};
            const shade_vec3 p = {(int32_t)px3, (int32_t)py3, (int32_t)pz3};
            int32_t rgb[3];
            shade_illuminate(light, nn, p, rgb);
            shade_pack_pixel(px + (unsigned)i * bpp, fmt, (uint32_t)(rgb[0] + 32768) >> 16,
                             (uint32_t)(rgb[1] + 32768) >> 16, (uint32_t)(rgb[2] + 32768) >> 16);
        }
        depth += ddepth;
        ax += dx, ay += dy, az += dz;
        if (with_pos)
            px3 += dpx, py3 += dpy, pz3 += dpz;
    }
    *covered += fresh;
}

static void span_phong(frame *f, const span *sp)
{
    const shade_lighting *light = &f->obj[sp->left->object].light;
    uint8_t *px = f->row + (size_t)sp->x * f->bpp;
    uint16_t *z = f->zrow + sp->x;
    switch (f->format) {
    case SHADE_GRAY8: phong_loop(px, z, sp, light, SHADE_GRAY8, 1, &f->st.pixels_covered); break;
    case SHADE_RGB565: phong_loop(px, z, sp, light, SHADE_RGB565, 2, &f->st.pixels_covered); break;
    default: phong_loop(px, z, sp, light, SHADE_RGB888, 3, &f->st.pixels_covered); break;
    }
}

/* Per-pixel steps for the span between edges l and r on this row: a triangle's come from its
 * plane (found at activation); other polygons' from one reciprocal of the span width and one
 * multiply per attribute. */
static void fill_span(frame *f, const edge *l, const edge *r)
{
    /* Pixel x is inside when its centre x + 1/2 lies in [xl, xr): the top-left rule's
     * left-inclusive half. First pixel ceil(xl - 1/2), end ceil(xr - 1/2). */
    const int64_t half = INT64_C(1) << 31, one = INT64_C(1) << 32;
    int64_t x0 = shade_asr64(l->x_q32 - half + one - 1, 32), x1 = shade_asr64(r->x_q32 - half + one - 1, 32);
    if (x0 < 0)
        x0 = 0;
    if (x1 > f->w)
        x1 = f->w;
    if (x0 >= x1)
        return;
    span sp;
    sp.x = (int32_t)x0;
    sp.n = (int32_t)(x1 - x0);
    f->st.span_pixels += (uint32_t)sp.n;
    sp.left = l;
    const int64_t w_q16 = (r->x_q32 - l->x_q32) >> 16;             /* >= 0: edges are sorted */
    const int64_t off_q16 = (x0 * one + half - l->x_q32) >> 16;    /* first centre - xl, >= 0 */
    const unsigned na = f->nattr;
    if (l->planar) {
        sp.ddepth = l->ddepth_dx;
        sp.depth = step_span_start(l->depth_q30, sp.ddepth, off_q16);
        for (unsigned k = 0; k < na; k++) {
            sp.da[k] = l->attr[2 * na + k];
            sp.a[k] = step_span_start(l->attr[k], sp.da[k], off_q16);
        }
    } else if (w_q16 >= SHADE_ONE_Q16) {
        const int64_t recip = step_span_recip(w_q16);
        sp.ddepth = step_span_delta(l->depth_q30, r->depth_q30, recip);
        sp.depth = step_span_start(l->depth_q30, sp.ddepth, off_q16);
        for (unsigned k = 0; k < na; k++) {
            sp.da[k] = step_span_delta(l->attr[k], r->attr[k], recip);
            sp.a[k] = step_span_start(l->attr[k], sp.da[k], off_q16);
        }
    } else {
        /* Narrower than a pixel: at most one pixel, at t = off / w along the span. */
        const int64_t t_q16 = w_q16 > 0 ? (off_q16 * SHADE_ONE_Q16) / w_q16 : 0;
        sp.ddepth = 0;
        sp.depth = (int32_t)(l->depth_q30 + shade_asr64((int64_t)(r->depth_q30 - l->depth_q30) * t_q16, 16));
        for (unsigned k = 0; k < na; k++) {
            sp.da[k] = 0;
            sp.a[k] = (int32_t)(l->attr[k] + shade_asr64(((int64_t)r->attr[k] - l->attr[k]) * t_q16, 16));
        }
    }
    switch (f->s->shading) {
    case SHADE_FLAT: span_flat(f, &sp); break;
    case SHADE_GOURAUD:
        for (unsigned k = 0; k < 3 && l->clamp; k++)
            keep_in_range(&sp.a[k], &sp.da[k], sp.n);
        span_gouraud(f, &sp);
        break;
    default: span_phong(f, &sp); break;
    }
}

/* Moves an edge down one row: the constant-step update I' = I + dI for every attribute. */
static void step_edge(edge *e, unsigned nattr)
{
    e->x_q32 += e->dx_q32;
    e->depth_q30 = step_add(e->depth_q30, e->ddepth_q30);
    int32_t *a = e->attr;
    const int32_t *d = e->attr + nattr;
    for (unsigned k = 0; k < nattr; k++)
        a[k] = step_add(a[k], d[k]);
}

/* Draws every polygon's spans on row y, then steps or retires its edges. A polygon's edges are
 * contiguous in the list, so one walk takes each polygon as a group. */
static void draw_row(frame *f, int32_t y)
{
    uint16_t prev = NIL, i = f->head_edge;
    while (i != NIL) {
        edge *group[CLIP_VERTS], *cross[CLIP_VERTS];
        uint16_t index[CLIP_VERTS];
        unsigned ng = 0, nc = 0;
        const uint32_t poly = edge_at(f, i)->poly;
        while (i != NIL && ng < CLIP_VERTS) {
            edge *e = edge_at(f, i);
            if (e->poly != poly)
                break;
            group[ng] = e;
            index[ng++] = i;
            if (e->y_first <= y) {
                unsigned k = nc++; /* insertion sort by x */
                while (k > 0 && cross[k - 1]->x_q32 > e->x_q32) {
                    cross[k] = cross[k - 1];
                    k--;
                }
                cross[k] = e;
            }
            i = e->next;
        }
        for (unsigned k = 0; k + 1 < nc; k += 2) /* even-odd pairs */
            fill_span(f, cross[k], cross[k + 1]);
        for (unsigned k = 0; k < ng; k++) {
            edge *e = group[k];
            if (e->y_first <= y && e->y_last == y) { /* retire */
                if (prev == NIL)
                    f->head_edge = e->next;
                else
                    edge_at(f, prev)->next = e->next;
                if (f->tail_edge == index[k])
                    f->tail_edge = prev;
                e->next = f->free_edge;
                f->free_edge = index[k];
                continue;
            }
            if (e->y_first <= y)
                step_edge(e, f->nattr);
            prev = index[k];
        }
    }
}

/* ---- frame ----------------------------------------------------------------------------- */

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
    if (c->tan_half_x < 256 || c->tan_half_x > (256 << 16) || c->tan_half_y < 256 ||
        c->tan_half_y > (256 << 16) || c->near < 16 || c->near > (256 << 16))
        return 0;
    return 1;
}

/* Background into the pixel row, zero into the depth row: one pixel written, then doubled. */
static void clear_row(frame *f, const uint8_t bg[3])
{
    memset(f->zrow, 0, sizeof(uint16_t) * f->w);
    const size_t total = (size_t)f->w * f->bpp;
    memcpy(f->row, bg, f->bpp);
    for (size_t done = f->bpp; done < total; done *= 2)
        memcpy(f->row + done, f->row, done < total - done ? done : total - done);
}

static int emit_row(frame *f, const shade_sink *sink, int32_t y)
{
    return sink->write_row(sink->user, (uint16_t)y, f->row, f->w);
}

shade_status shade_render(const shade_scene *s, const shade_target *t, void *work, size_t work_bytes,
                          shade_stats *stats)
{
    frame f;
    f.st = (shade_stats){0};
    if (stats)
        *stats = f.st;
    if (!check_scene(s, t) || !work || ((uintptr_t)work & 7u))
        return SHADE_ERR_ARGS;
    for (uint8_t i = 0; i < s->object_count; i++)
        if (shade_mesh_check(s->objects[i].mesh) != 0)
            return SHADE_ERR_MESH;

    shade_work_dims d;
    shade_scene_dims(s, t->width, t->height, t->format, &d);
    if (d.vertices > (UINT32_C(1) << 24) || d.polygons > (UINT32_C(1) << 24))
        return SHADE_ERR_ARGS;
    d.edges = 0;
    const size_t fixed = fixed_bytes(&d);
    if (work_bytes < fixed + pool_bytes(&d))
        return SHADE_ERR_WORK;

    f.s = s;
    f.w = t->width;
    f.h = t->height;
    f.format = t->format;
    f.bpp = shade_format_bytes(t->format);
    f.nattr = attrs_for(s->shading);
    /* Guard half-width per unit depth: tan * GUARD_PX / (W / 2), capped at 2^30 so that the
     * product with any depth fits in 64 bits. */
    const int64_t kx = (int64_t)s->camera.tan_half_x * (2 * GUARD_PX) / t->width;
    const int64_t ky = (int64_t)s->camera.tan_half_y * (2 * GUARD_PX) / t->height;
    f.guard_kx_q16 = kx > (INT64_C(1) << 30) ? (INT64_C(1) << 30) : kx;
    f.guard_ky_q16 = ky > (INT64_C(1) << 30) ? (INT64_C(1) << 30) : ky;

    uint8_t *w = work;
    f.obj = (objstate *)(void *)w;
    w += align8(sizeof(objstate) * d.objects);
    f.vc = (vcache *)(void *)w;
    w += align8(sizeof(vcache) * d.vertices);
    f.bucket_head = (int32_t *)(void *)w;
    w += align8(sizeof(int32_t) * (d.height + 1u));
    f.wide_links = wide_links(d.polygons);
    f.bucket_next = w;
    w += align8((f.wide_links ? 4u : 2u) * (size_t)d.polygons);
    f.zrow = (uint16_t *)(void *)w;
    w += align8(sizeof(uint16_t) * d.width);
    f.row = w;
    w += align8((size_t)f.bpp * d.width);
    f.edge_pool = w;
    f.edge_delta = (int32_t *)(void *)w;
    f.edge_stride = edge_stride(s->shading);
    const size_t cap = (work_bytes - fixed) / f.edge_stride;
    f.edge_capacity = cap > NIL - 1u ? NIL - 1u : (uint32_t)cap;
    f.st.edge_capacity = f.edge_capacity;

    uint32_t vbase = 0, pbase = 0;
    for (uint8_t i = 0; i < s->object_count; i++) {
        objstate *o = &f.obj[i];
        const shade_object *ob = &s->objects[i];
        const shade_transform to_eye = shade_transform_compose(&s->camera.view, &ob->model);
        fold_transform(o, &to_eye);
        o->normal_rot = shade_mat3_mul(&s->camera.view.rot, &ob->model.rot);
        shade_lighting_setup(&o->light, &ob->material, s->ambient, s->lights, s->light_count,
                             &s->camera.view, (s->flags & SHADE_LOCAL_VIEWER) != 0);
        o->first_vertex = vbase;
        o->first_polygon = pbase;
        vbase += ob->mesh->vertex_count;
        pbase += ob->mesh->polygon_count;
    }

    vertex_pass(&f);

    /* Polygon pass: file drawable polygons under their top row, count edges per row. */
    for (int32_t y = 0; y <= f.h; y++)
        f.bucket_head[y] = -1, f.edge_delta[y] = 0;
    for (uint8_t i = 0; i < s->object_count; i++) {
        const shade_mesh *m = s->objects[i].mesh;
        for (uint32_t p = 0; p < m->polygon_count; p++) {
            pvert pv[CLIP_VERTS];
            unsigned n;
            int clipped;
            const int r = build_polygon(&f, i, p, 0, pv, &n, &clipped);
            f.st.polygons_clipped += (uint32_t)clipped;
            if (r == BUILD_CULLED) {
                f.st.polygons_culled++;
                continue;
            }
            int32_t top = INT32_MAX;
            uint32_t edges = 0;
            if (r == BUILD_DRAW)
                for (unsigned k = 0; k < n; k++) {
                    const pvert *a = &pv[k], *b = &pv[(k + 1) % n];
                    int32_t y0, y1;
                    if (a->y_q4 == b->y_q4 ||
                        !edge_rows(&f, a->y_q4 < b->y_q4 ? a->y_q4 : b->y_q4,
                                   a->y_q4 < b->y_q4 ? b->y_q4 : a->y_q4, &y0, &y1))
                        continue;
                    top = y0 < top ? y0 : top;
                    edges++;
                    f.edge_delta[y1 + 1]--;
                }
            if (edges == 0) {
                f.st.polygons_skipped++;
                continue;
            }
            f.edge_delta[top] += (int32_t)edges;
            const uint32_t g = f.obj[i].first_polygon + p;
            set_next_polygon(&f, g, f.bucket_head[top]);
            f.bucket_head[top] = (int32_t)g;
            f.st.polygons_drawn++;
        }
    }
    int64_t active = 0;
    for (int32_t y = 0; y < f.h; y++) {
        active += f.edge_delta[y];
        if (active > f.st.edges_needed)
            f.st.edges_needed = (uint32_t)active;
    }
    if (stats)
        *stats = f.st;
    if (f.st.edges_needed > f.edge_capacity)
        return SHADE_ERR_EDGES;
    if (!t->sink)
        return SHADE_OK;

    /* Free list of edges, then the scanlines. */
    for (uint32_t i = 0; i < f.st.edges_needed; i++)
        edge_at(&f, (uint16_t)i)->next = (uint16_t)(i + 1 < f.st.edges_needed ? i + 1 : NIL);
    f.free_edge = f.st.edges_needed ? 0 : NIL;
    f.head_edge = f.tail_edge = NIL;

    uint8_t bg[3];
    shade_pack_pixel(bg, f.format, s->background[0], s->background[1], s->background[2]);
    const shade_sink *sink = t->sink;
    if (sink->begin_frame && sink->begin_frame(sink->user, f.w, f.h, f.format))
        return SHADE_ERR_SINK;
    for (int32_t y = 0; y < f.h; y++) {
        for (int32_t g = f.bucket_head[y]; g >= 0; g = next_polygon(&f, (uint32_t)g))
            activate(&f, (uint32_t)g);
        clear_row(&f, bg);
        draw_row(&f, y);
        if (emit_row(&f, sink, y))
            return SHADE_ERR_SINK;
    }
    if (sink->end_frame && sink->end_frame(sink->user))
        return SHADE_ERR_SINK;
    if (stats)
        *stats = f.st;
    return SHADE_OK;
}
