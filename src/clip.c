/* clip.c - polygon assembly: a polygon's screen vertices from the vertex cache, or, when some
 * vertex lies outside the near plane or the guard band, from clipping it in eye space
 * (Sutherland-Hodgman) and projecting the cut polygon. Then the back-face test. */
#include "frame.h"

/* An eye-space vertex during clipping. */
typedef struct cvert {
    int64_t e[3]; /* q16_16 */
    int32_t a[MAX_ATTRS];
} cvert;

static int64_t clip_distance(const frame *f, const int64_t e[3], uint8_t plane)
{
    const int64_t depth = -e[2];
    switch (plane) {
    case CLIP_NEAR: return depth - f->s->camera.near;
    case CLIP_LEFT: return e[0] + shade_asr64(f->clip_kx_q16 * depth, 16);
    case CLIP_RIGHT: return shade_asr64(f->clip_kx_q16 * depth, 16) - e[0];
    case CLIP_BOTTOM: return e[1] + shade_asr64(f->clip_ky_q16 * depth, 16);
    default: return shade_asr64(f->clip_ky_q16 * depth, 16) - e[1];
    }
}

/* Against one plane. The cut point is always computed from the inside vertex towards the
 * outside one, so two polygons sharing an edge cut it identically. */
static unsigned clip_plane(const frame *f, const cvert *in, unsigned n, cvert *out, uint8_t plane, unsigned na)
{
    unsigned m = 0;
    for (unsigned i = 0; i < n; i++) {
        const cvert *a = &in[i], *b = &in[(i + 1) % n];
        const int64_t da = clip_distance(f, a->e, plane), db = clip_distance(f, b->e, plane);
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
        const int64_t t_q30 = (din * (INT64_C(1) << 30)) / (din - dout); /* in [0, 2^30] */
        cvert *c = &out[m++];
        for (int k = 0; k < 3; k++)
            c->e[k] = pin->e[k] + shade_asr64((pout->e[k] - pin->e[k]) * t_q30, 30);
        for (unsigned k = 0; k < na; k++)
            c->a[k] = (int32_t)(pin->a[k] + shade_asr64(((int64_t)pout->a[k] - pin->a[k]) * t_q30, 30));
    }
    return m;
}

/* Clips the eye-space polygon eye[0..n) (with attributes, when nattr > 0) against `planes`
 * and projects what is left into out[]. Returns its vertex count, or 0 when fewer than three
 * are left. out[] must hold CLIP_VERTS. */
unsigned shade__clip_polygon(const frame *f, const int64_t (*eye)[3], const int32_t (*attrs)[MAX_ATTRS],
                             unsigned n, uint8_t planes, unsigned nattr, pvert *out)
{
    cvert buf[2][CLIP_VERTS];
    for (unsigned k = 0; k < n; k++) {
        for (int c = 0; c < 3; c++)
            buf[0][k].e[c] = eye[k][c];
        for (unsigned a = 0; a < nattr; a++)
            buf[0][k].a[a] = attrs[k][a];
    }
    unsigned cn = n, cur = 0;
    for (uint8_t plane = CLIP_NEAR; plane <= CLIP_TOP && cn >= 3; plane = (uint8_t)(plane << 1)) {
        if (!(planes & plane))
            continue;
        cn = clip_plane(f, buf[cur], cn, buf[cur ^ 1u], plane, nattr);
        cur ^= 1u;
    }
    if (cn < 3)
        return 0;
    for (unsigned k = 0; k < cn; k++) {
        shade__project(f, buf[cur][k].e, &out[k].x_q4, &out[k].y_q4, &out[k].z);
        out[k].x_q4 += 8 * f->w;
        out[k].y_q4 += 8 * f->h;
        for (unsigned a = 0; a < nattr; a++)
            out[k].a[a] = buf[cur][k].a[a];
    }
    return cn;
}

/* A polygon's last tests from twice its signed screen area (y runs down, so front faces come
 * out negative) and its screen x extent. */
static int area_test(const frame *f, int64_t area2, int32_t minx, int32_t maxx)
{
    if (area2 == 0 || maxx <= 8 || minx > 16 * f->w - 8)
        return BUILD_SKIPPED;
    if (area2 > 0 && !(f->s->flags & SHADE_NO_CULL))
        return BUILD_CULLED;
    return BUILD_DRAW;
}

/* Assembles polygon p of object oi into screen vertices, with their attributes when
 * with_attrs (the polygon pass needs only positions). Returns BUILD_DRAW with *n set, or why
 * it is not drawn. *clipped says whether it went through the clipper. */
int shade__build_polygon(frame *f, uint8_t oi, uint32_t p, int with_attrs, pvert *pv, unsigned *n,
                         int *clipped)
{
    const objstate *o = &f->obj[oi];
    const shade_mesh *m = f->s->objects[oi].mesh;
    const uint32_t first = shade_mesh_poly_first(m, p), count = shade_mesh_poly_count(m, p);
    const uint16_t *idx = m->indices + first;
    const vcache *vc = f->vc + o->first_vertex;
    *clipped = 0;
    if (count == 3) { /* the common case, without the loops */
        const int r = shade__assemble_triangle(f, o, m, idx, !(f->s->flags & SHADE_NO_CULL), with_attrs, pv);
        *n = 3;
        if (r != BUILD_GENERAL)
            return r;
    }
    /* The common case, every vertex in the cache band: its screen vertices, twice its signed
     * area and its x extent in one pass over the cache (the area from the cache's offsets from
     * the frame's centre, the same exactly), and the rest only for a polygon that is drawn. */
    const int32_t cx = 8 * f->w, cy = 8 * f->h;
    int64_t area2 = 0;
    int32_t minx = INT32_MAX, maxx = INT32_MIN;
    uint32_t k = 0;
    for (const vcache *b = &vc[idx[count - 1]]; k < count; k++) {
        const vcache *c = &vc[idx[k]];
        if (c->x == VC_CLIPPED)
            break;
        pv[k].x_q4 = cx + c->x;
        pv[k].y_q4 = cy + c->y;
        pv[k].z = (uint32_t)c->z << 16;
        area2 += recip_smul(b->x, c->y) - recip_smul(c->x, b->y);
        minx = c->x < minx ? c->x : minx;
        maxx = c->x > maxx ? c->x : maxx;
        b = c;
    }
    if (k == count) {
        *n = count;
        const int r = area_test(f, area2, cx + minx, cx + maxx);
        if (r == BUILD_DRAW && with_attrs)
            for (k = 0; k < count; k++)
                shade__vertex_attrs(f, o, m, idx[k], pv[k].a);
        return r;
    }
    uint8_t any = 0, all = 0xFF;
    for (k = 0; k < count; k++) {
        const vcache *c = &vc[idx[k]];
        const uint8_t code = c->x == VC_CLIPPED ? (uint8_t)c->y : 0;
        any |= code;
        all &= code;
    }
    if (all)
        return BUILD_SKIPPED; /* wholly outside one plane */
    int64_t eye[SHADE_MAX_POLY_VERTS][3];
    int32_t attrs[SHADE_MAX_POLY_VERTS][MAX_ATTRS];
    for (k = 0; k < count; k++) {
        shade__eye_point(o, shade__mesh_point(m, idx[k]), eye[k]);
        if (with_attrs)
            shade__vertex_attrs(f, o, m, idx[k], attrs[k]);
    }
    *n = shade__clip_polygon(f, (const int64_t(*)[3])eye, (const int32_t(*)[MAX_ATTRS])attrs, count, any,
                             with_attrs ? f->nattr : 0, pv);
    if (*n == 0)
        return BUILD_SKIPPED;
    *clipped = 1;
    area2 = 0;
    minx = INT32_MAX, maxx = INT32_MIN;
    for (k = 0; k < *n; k++) {
        const pvert *a = &pv[k], *b = &pv[k + 1 < *n ? k + 1 : 0];
        area2 += recip_smul(a->x_q4, b->y_q4) - recip_smul(b->x_q4, a->y_q4);
        minx = a->x_q4 < minx ? a->x_q4 : minx;
        maxx = a->x_q4 > maxx ? a->x_q4 : maxx;
    }
    return area_test(f, area2, minx, maxx);
}
