/* meshbuild.c - from what a mesh file says to the renderer's mesh (see meshbuild.h). */
#include "meshbuild.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define COORD_LIMIT 32767.0 /* the q16_16 range, in model units */

int mb_push(mb_vec *v, const void *item)
{
    if (v->n == v->cap) {
        const size_t cap = v->cap ? 2 * v->cap : 1024;
        void *p = realloc(v->p, cap * v->size);
        if (!p)
            return -1;
        v->p = p;
        v->cap = cap;
    }
    memcpy((char *)v->p + v->n * v->size, item, v->size);
    v->n++;
    return 0;
}

mesh_info *mesh_read_start(host_mesh *out, mesh_info *info, mesh_info *local, const char *format)
{
    info = info ? info : local;
    memset(info, 0, sizeof *info);
    memset(out, 0, sizeof *out);
    snprintf(info->format, sizeof info->format, "%s", format);
    return info;
}

void mesh_raw_init(mesh_raw *r, const char *name, int binary, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    r->name = name;
    r->binary = binary;
    r->index_base = 1;
    r->err = err;
    r->errlen = errlen;
    r->pos.size = r->nrm.size = sizeof(double[3]);
    r->corners.size = sizeof(mb_corner);
    r->face_start.size = r->face_where.size = sizeof(uint32_t);
}

void mesh_raw_free(mesh_raw *r)
{
    free(r->pos.p);
    free(r->nrm.p);
    free(r->corners.p);
    free(r->face_start.p);
    free(r->face_where.p);
    memset(&r->pos, 0, sizeof r->pos);
    r->nrm = r->corners = r->face_start = r->face_where = r->pos;
}

int mesh_raw_fail(const mesh_raw *r, uint64_t where, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (r->binary)
        snprintf(r->err, r->errlen, "%s: byte %llu: %s", r->name, (unsigned long long)where, msg);
    else
        snprintf(r->err, r->errlen, "%s:%llu: %s", r->name, (unsigned long long)where, msg);
    return -1;
}

int mesh_raw_face(mesh_raw *r, const mb_corner *c, uint32_t n, uint64_t where)
{
    const uint32_t start = (uint32_t)r->corners.n, at = where > UINT32_MAX ? UINT32_MAX : (uint32_t)where;
    for (uint32_t i = 0; i < n; i++)
        if (mb_push(&r->corners, &c[i]))
            return mesh_raw_fail(r, where, "out of memory");
    if (mb_push(&r->face_start, &start) || mb_push(&r->face_where, &at))
        return mesh_raw_fail(r, where, "out of memory");
    return 0;
}

typedef struct hmap { uint64_t *keys; uint32_t *vals; size_t cap; } hmap;

static int hmap_init(hmap *h, size_t n)
{
    h->cap = 16;
    while (h->cap < 2 * n + 16)
        h->cap *= 2;
    h->keys = malloc(h->cap * sizeof *h->keys);
    h->vals = malloc(h->cap * sizeof *h->vals);
    if (!h->keys || !h->vals)
        return -1;
    memset(h->keys, 0xFF, h->cap * sizeof *h->keys);
    return 0;
}

/* The value for key, inserting `val` if absent. Keys must not be UINT64_MAX. */
static uint32_t hmap_get(hmap *h, uint64_t key, uint32_t val)
{
    uint64_t x = key; /* splitmix64's finaliser: every key bit reaches the low bits */
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9u;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBu;
    x ^= x >> 31;
    size_t i = (size_t)x & (h->cap - 1);
    while (h->keys[i] != UINT64_MAX) {
        if (h->keys[i] == key)
            return h->vals[i];
        i = (i + 1) & (h->cap - 1);
    }
    h->keys[i] = key;
    h->vals[i] = val;
    return val;
}

static void hmap_free(hmap *h)
{
    free(h->keys);
    free(h->vals);
}

/* Three 32-bit values folded into a map key. Different triples may share a key: every user
 * compares the real values on a hit. */
static uint64_t key3(uint32_t a, uint32_t b, uint32_t c)
{
    const uint64_t k = (uint64_t)a ^ (uint64_t)b << 21 ^ (uint64_t)c << 42 ^ (uint64_t)c >> 22;
    return k == UINT64_MAX ? 0 : k;
}

static void unit_d(double v[3])
{
    const double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        v[0] /= l, v[1] /= l, v[2] /= l;
}

static shade_vec3_q14 to_q14(const double v[3])
{
    const shade_vec3_q14 q = {(int16_t)lround(v[0] * 16384), (int16_t)lround(v[1] * 16384), (int16_t)lround(v[2] * 16384)};
    return q;
}

int mesh_raw_build(mesh_raw *r, const mesh_options *opt, uint64_t file_end, host_mesh *out, mesh_info *info)
{
    mesh_info local;
    if (!info) {
        memset(&local, 0, sizeof local);
        info = &local;
    }
    memset(out, 0, sizeof *out);
    int rc = 0;
    const double (*pos)[3] = r->pos.p;
    const double (*nrm)[3] = r->nrm.p;
    mb_corner *cs = r->corners.p;
    const uint32_t *fs = r->face_start.p, *fl = r->face_where.p;
    const size_t nf = r->face_start.n, nc = r->corners.n;
    info->file_vertices = (uint32_t)r->pos.n;
    info->file_normals = (uint32_t)r->nrm.n;
    info->file_faces = (uint32_t)nf;
    if (rc == 0 && r->pos.n == 0)
        rc = mesh_raw_fail(r, file_end, "no vertices");
    if (rc == 0 && nf == 0)
        rc = mesh_raw_fail(r, file_end, "no faces");
    int all_vn = 1;
    for (size_t k = 0; rc == 0 && k < nf; k++) {
        const size_t end = k + 1 < nf ? fs[k + 1] : nc;
        for (size_t i = fs[k]; i < end; i++) {
            if (cs[i].v < 0 || (size_t)cs[i].v >= r->pos.n)
                rc = mesh_raw_fail(r, fl[k], "vertex index %lld is out of range (the file has %zu vertices)",
                                   (long long)cs[i].v + r->index_base, r->pos.n);
            else if (cs[i].vn >= 0 && (size_t)cs[i].vn >= r->nrm.n)
                rc = mesh_raw_fail(r, fl[k], "normal index %lld is out of range (the file has %zu normals)",
                                   (long long)cs[i].vn + r->index_base, r->nrm.n);
            all_vn &= cs[i].vn >= 0;
            if (rc)
                break;
        }
    }
    /* bounding box and fit */
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; rc == 0 && i < r->pos.n; i++)
        for (int a = 0; a < 3; a++)
            lo[a] = fmin(lo[a], pos[i][a]), hi[a] = fmax(hi[a], pos[i][a]);
    double centre[3] = {0, 0, 0}, scale = 1;
    if (rc == 0) {
        memcpy(info->min, lo, sizeof lo);
        memcpy(info->max, hi, sizeof hi);
        if (!opt->no_fit) {
            /* In quarters, so that neither the extent nor the centre can overflow even for
             * coordinates near the largest double: fitted = (p/4 - centre/4) / (half extent/4). */
            double half = 0;
            for (int a = 0; a < 3; a++) {
                centre[a] = (lo[a] / 4 + hi[a] / 4) / 2;
                half = fmax(half, (hi[a] / 4 - lo[a] / 4) / 2);
            }
            scale = half > 0 ? 1 / half : 1;
        } else {
            for (int a = 0; a < 3; a++)
                if (fabs(lo[a]) > COORD_LIMIT || fabs(hi[a]) > COORD_LIMIT)
                    rc = mesh_raw_fail(r, file_end, "coordinates reach %g; without fitting they must stay within +-%g "
                              "(the q16_16 range)", fmax(fabs(lo[a]), fabs(hi[a])), COORD_LIMIT);
        }
    }
    shade_vec3 *fixed = rc == 0 ? malloc(r->pos.n * sizeof *fixed) : NULL;
    uint32_t *weld = rc == 0 ? malloc(r->pos.n * sizeof *weld) : NULL;
    if (rc == 0 && (!fixed || !weld))
        rc = mesh_raw_fail(r, file_end, "out of memory");
    hmap h = {0, 0, 0};
    if (rc == 0 && hmap_init(&h, r->pos.n))
        rc = mesh_raw_fail(r, file_end, "out of memory");
    for (size_t i = 0; rc == 0 && i < r->pos.n; i++) {
        const double q = opt->no_fit ? 1 : 0.25; /* centre and scale are in quarters when fitting */
        fixed[i].x = shapes_q16((pos[i][0] * q - centre[0]) * scale);
        fixed[i].y = shapes_q16((pos[i][1] * q - centre[1]) * scale);
        fixed[i].z = shapes_q16((pos[i][2] * q - centre[2]) * scale);
        /* weld: the first vertex at the same position stands for all (exact q16_16 match) */
        weld[i] = opt->weld ? hmap_get(&h, key3((uint32_t)fixed[i].x, (uint32_t)fixed[i].y, (uint32_t)fixed[i].z),
                                       (uint32_t)i)
                            : (uint32_t)i;
        if (opt->weld && memcmp(&fixed[weld[i]], &fixed[i], sizeof fixed[i]) != 0)
            weld[i] = (uint32_t)i; /* a hash collision, not the same point */
    }
    hmap_free(&h);
    /* per-face normals (for the crease angle) */
    double (*fn)[3] = rc == 0 && opt->crease_deg > 0 && !all_vn ? calloc(nf, sizeof *fn) : NULL;
    if (rc == 0 && opt->crease_deg > 0 && !all_vn && !fn)
        rc = mesh_raw_fail(r, file_end, "out of memory");
    for (size_t k = 0; fn && k < nf; k++) {
        const size_t end = k + 1 < nf ? fs[k + 1] : nc, n = end - fs[k];
        for (size_t i = 0; i < n; i++) { /* Newell */
            const shade_vec3 a = fixed[weld[cs[fs[k] + i].v]], b = fixed[weld[cs[fs[k] + (i + 1) % n].v]];
            fn[k][0] += ((double)a.y - b.y) * ((double)a.z + b.z);
            fn[k][1] += ((double)a.z - b.z) * ((double)a.x + b.x);
            fn[k][2] += ((double)a.x - b.x) * ((double)a.y + b.y);
        }
        unit_d(fn[k]);
    }
    /* faces around each welded vertex, for the crease angle */
    uint32_t *around_start = NULL, *around = NULL;
    if (fn) {
        around_start = calloc(r->pos.n + 1, sizeof *around_start);
        around = malloc(nc * sizeof *around);
        if (!around_start || !around)
            rc = mesh_raw_fail(r, file_end, "out of memory");
        /* each face once per vertex, however often the face names the vertex */
        uint32_t *last = rc == 0 ? malloc(r->pos.n * sizeof *last) : NULL;
        if (rc == 0 && !last)
            rc = mesh_raw_fail(r, file_end, "out of memory");
        for (size_t i = 0; last && i < r->pos.n; i++)
            last[i] = UINT32_MAX;
        for (size_t k = 0; rc == 0 && k < nf; k++)
            for (size_t i = fs[k]; i < (k + 1 < nf ? fs[k + 1] : nc); i++) {
                const uint32_t w = weld[cs[i].v];
                if (last[w] != (uint32_t)k)
                    around_start[w + 1]++, last[w] = (uint32_t)k;
            }
        for (size_t i = 0; rc == 0 && i < r->pos.n; i++)
            around_start[i + 1] += around_start[i];
        uint32_t *fill = rc == 0 ? calloc(r->pos.n, sizeof *fill) : NULL;
        for (size_t i = 0; fill && i < r->pos.n; i++)
            last[i] = UINT32_MAX;
        for (size_t k = 0; fill && k < nf; k++)
            for (size_t i = fs[k]; i < (k + 1 < nf ? fs[k + 1] : nc); i++) {
                const uint32_t w = weld[cs[i].v];
                if (last[w] != (uint32_t)k) {
                    around[around_start[w] + fill[w]++] = (uint32_t)k;
                    last[w] = (uint32_t)k;
                }
            }
        free(last);
        free(fill);
    }
    /* final vertices: unique (position, normal) pairs */
    mb_vec vpos = {0, 0, 0, sizeof(shade_vec3)}, vnrm = {0, 0, 0, sizeof(shade_vec3_q14)};
    mb_vec idx = {0, 0, 0, sizeof(uint16_t)}, starts = {0, 0, 0, sizeof(uint32_t)};
    mb_vec vsrc = {0, 0, 0, sizeof(uint32_t)}; /* the (welded) file vertex each one comes from */
    hmap vh = {0, 0, 0};
    if (rc == 0 && hmap_init(&vh, nc))
        rc = mesh_raw_fail(r, file_end, "out of memory");
    const double cos_crease = cos(opt->crease_deg * M_PI / 180);
    uint32_t *corner_vertex = rc == 0 ? malloc((nc ? nc : 1) * sizeof *corner_vertex) : NULL;
    for (size_t k = 0; rc == 0 && k < nf; k++) {
        const size_t end = k + 1 < nf ? fs[k + 1] : nc;
        for (size_t i = fs[k]; rc == 0 && i < end; i++) {
            const uint32_t w = weld[cs[i].v];
            shade_vec3_q14 n = {0, 0, 0};
            if (all_vn) {
                double v[3] = {nrm[cs[i].vn][0], nrm[cs[i].vn][1], nrm[cs[i].vn][2]};
                unit_d(v);
                n = to_q14(v);
            } else if (fn) {
                double s[3] = {0, 0, 0};
                for (uint32_t a = around_start[w]; a < around_start[w + 1]; a++) {
                    const double *o = fn[around[a]];
                    if (o[0] * fn[k][0] + o[1] * fn[k][1] + o[2] * fn[k][2] >= cos_crease - 1e-9)
                        s[0] += o[0], s[1] += o[1], s[2] += o[2];
                }
                unit_d(s);
                n = to_q14(s);
            }
            /* one vertex per (file vertex, normal) pair */
            const uint32_t fresh = (uint32_t)vpos.n;
            uint32_t vi = hmap_get(&vh, key3(w, (uint32_t)(uint16_t)n.x << 16 | (uint16_t)n.y, (uint16_t)n.z), fresh);
            if (vi != fresh && (((uint32_t *)vsrc.p)[vi] != w ||
                                memcmp(&((shade_vec3_q14 *)vnrm.p)[vi], &n, sizeof n) != 0))
                vi = fresh; /* another pair with the same key: this one gets its own vertex */
            if (vi == fresh) {
                if (mb_push(&vpos, &fixed[w]) || mb_push(&vnrm, &n) || mb_push(&vsrc, &w))
                    rc = mesh_raw_fail(r, fl[k], "out of memory");
                if (vpos.n > SHADE_MAX_VERTICES)
                    rc = mesh_raw_fail(r, fl[k], "the mesh needs more than %u vertices (after splitting by normal); "
                              "the renderer's 16-bit indices take at most %u", SHADE_MAX_VERTICES, SHADE_MAX_VERTICES);
            }
            corner_vertex[i] = vi;
        }
        /* polygons, with faces over the limit as a fan */
        const size_t n = end - fs[k];
        if (rc == 0 && n <= SHADE_MAX_POLY_VERTS) {
            const uint32_t st = (uint32_t)idx.n;
            rc = mb_push(&starts, &st) ? mesh_raw_fail(r, fl[k], "out of memory") : 0;
            for (size_t i = fs[k]; rc == 0 && i < end; i++) {
                const uint16_t v16 = (uint16_t)corner_vertex[i];
                rc = mb_push(&idx, &v16) ? mesh_raw_fail(r, fl[k], "out of memory") : 0;
            }
            info->poly_size_count[n]++;
        } else if (rc == 0) {
            info->fan_split++;
            for (size_t i = fs[k] + 1; rc == 0 && i + 1 < end; i++) {
                const uint32_t st = (uint32_t)idx.n;
                const uint16_t tri[3] = {(uint16_t)corner_vertex[fs[k]], (uint16_t)corner_vertex[i], (uint16_t)corner_vertex[i + 1]};
                rc = mb_push(&starts, &st) || mb_push(&idx, &tri[0]) || mb_push(&idx, &tri[1]) || mb_push(&idx, &tri[2])
                         ? mesh_raw_fail(r, fl[k], "out of memory") : 0;
                info->poly_size_count[3]++;
            }
        }
        if (rc == 0 && starts.n > (1u << 24))
            rc = mesh_raw_fail(r, fl[k], "more than %u polygons", 1u << 24);
    }
    hmap_free(&vh);
    if (rc == 0) {
        const uint32_t st = (uint32_t)idx.n;
        mb_push(&starts, &st);
        out->positions = vpos.p;
        out->normals = vnrm.p;
        out->indices = idx.p;
        out->poly_start = starts.p;
        out->mesh = (shade_mesh){.positions = out->positions, .normals = out->normals, .indices = out->indices,
                                 .poly_start = out->poly_start, .vertex_count = (uint32_t)vpos.n,
                                 .polygon_count = (uint32_t)starts.n - 1};
        /* polygons all of one size need no offsets (the renderer then finds polygon p at
         * p * size without a lookup) */
        const uint32_t *sp = out->poly_start;
        uint32_t one = out->mesh.polygon_count ? sp[1] - sp[0] : 0;
        for (uint32_t q = 1; one && q < out->mesh.polygon_count; q++)
            one = sp[q + 1] - sp[q] == one ? one : 0;
        if (one) {
            out->mesh.poly_start = NULL;
            out->mesh.poly_size = (uint8_t)one; /* at most SHADE_MAX_POLY_VERTS */
        }
        info->own_normals = all_vn;
        if (!all_vn && !fn && !shapes_compute_normals(out))
            rc = mesh_raw_fail(r, file_end, "out of memory");
        if (rc == 0 && !out->face_normals && !shapes_face_normals(out))
            rc = mesh_raw_fail(r, file_end, "out of memory");
        if (rc == 0 && shade_mesh_check(&out->mesh) != 0)
            rc = mesh_raw_fail(r, file_end, "internal error: the converted mesh does not check out");
        if (rc)
            shapes_free(out);
    } else {
        free(vpos.p);
        free(vnrm.p);
        free(idx.p);
        free(starts.p);
    }
    free(vsrc.p);
    free(corner_vertex);
    free(fixed);
    free(weld);
    free(fn);
    free(around_start);
    free(around);
    return rc;
}

/* ---- text tokens ----------------------------------------------------------------------- */

static void text_advance(mb_text *t)
{
    if (t->c == '\n')
        t->line++;
    t->c = getc(t->f);
    if (t->c != EOF)
        t->offset++;
    if (t->c == '\r') { /* CRLF or a lone CR: one line end */
        const int next = getc(t->f);
        if (next == '\n')
            t->offset++;
        else if (next != EOF)
            ungetc(next, t->f);
        t->c = '\n';
    }
}

void mb_text_init(mb_text *t, FILE *f)
{
    t->f = f;
    t->c = 0;
    t->line = 1;
    t->tok_line = 1;
    t->offset = 0;
    text_advance(t);
}

int mb_text_token(mb_text *t, char *buf, size_t cap)
{
    while (t->c != EOF && t->c != 0 && isspace(t->c))
        text_advance(t);
    t->tok_line = t->line;
    if (t->c == EOF)
        return 0;
    size_t n = 0;
    while (t->c != EOF && !isspace(t->c)) {
        if (t->c == 0)
            return -2;
        if (n + 1 >= cap)
            return -1;
        buf[n++] = (char)t->c;
        text_advance(t);
    }
    buf[n] = 0;
    return 1;
}

void mb_text_skip_line(mb_text *t)
{
    while (t->c != EOF && t->c != '\n')
        text_advance(t);
}

int mb_number(const char *tok, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(tok, &end);
    return end != tok && *end == 0 && isfinite(*out) ? 0 : -1;
}

int mb_integer(const char *tok, long long lo, long long hi, long long *out)
{
    char *end;
    errno = 0;
    *out = strtoll(tok, &end, 10);
    return end != tok && *end == 0 && errno == 0 && *out >= lo && *out <= hi ? 0 : -1;
}
