/* obj.c - the OBJ loader (see obj.h). */
#include "obj.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define TOKEN_MAX 128
#define COORD_LIMIT 32767.0 /* the q16_16 range, in model units */

typedef struct vec { void *p; size_t n, cap, size; } vec;

static int vec_push(vec *v, const void *item)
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

typedef struct corner { int32_t v, vn; } corner;

typedef struct parser {
    FILE *f;
    const char *name;
    uint32_t line;
    int c; /* the character ahead */
    char *err;
    size_t errlen;
    vec pos, nrm, corners, face_start, face_line;
    obj_info *info;
} parser;

static int fail(parser *p, uint32_t line, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(p->err, p->errlen, "%s:%u: %s", p->name, line, msg);
    return -1;
}

/* The next character, with every line end (LF, CRLF, or a lone CR) read as one '\n'. */
static void advance(parser *p)
{
    p->c = getc(p->f);
    if (p->c == '\r') {
        const int next = getc(p->f);
        if (next != '\n' && next != EOF)
            ungetc(next, p->f);
        p->c = '\n';
    }
}

static void skip_blanks(parser *p)
{
    while (p->c == ' ' || p->c == '\t' || p->c == '\r' || p->c == '\v' || p->c == '\f')
        advance(p);
}

static int at_line_end(const parser *p) { return p->c == '\n' || p->c == EOF || p->c == '#'; }

static void skip_line(parser *p)
{
    while (p->c != '\n' && p->c != EOF)
        advance(p);
}

/* The next blank-separated token on this line into buf; 0 at the end of the line, -1 if too long. */
static int token(parser *p, char *buf)
{
    skip_blanks(p);
    if (at_line_end(p))
        return 0;
    size_t n = 0;
    while (!at_line_end(p) && !isspace(p->c)) {
        if (n + 1 >= TOKEN_MAX)
            return -1;
        if (p->c == 0)
            return -2;
        buf[n++] = (char)p->c;
        advance(p);
    }
    buf[n] = 0;
    return 1;
}

static int read_numbers(parser *p, const char *what, int want, double *out)
{
    char t[TOKEN_MAX];
    for (int i = 0; i < want; i++) {
        const int r = token(p, t);
        if (r == -1)
            return fail(p, p->line, "number too long in '%s'", what);
        if (r == -2)
            return fail(p, p->line, "binary data (a NUL byte) in '%s'", what);
        if (r == 0)
            return fail(p, p->line, "'%s' needs %d numbers, found %d", what, want, i);
        char *end;
        errno = 0;
        out[i] = strtod(t, &end);
        if (*end != 0 || end == t)
            return fail(p, p->line, "'%s' is not a number", t);
        if (!isfinite(out[i]))
            return fail(p, p->line, "'%s' is not a finite number", t);
    }
    /* extras (a w, vertex colours) are allowed and passed over */
    skip_line(p);
    return 0;
}

static int parse_index(parser *p, const char *s, size_t len, size_t count, const char *kind, int32_t *out)
{
    char buf[32];
    if (len == 0 || len >= sizeof buf)
        return fail(p, p->line, "bad %s index '%.*s'", kind, (int)(len < 40 ? len : 40), s);
    memcpy(buf, s, len);
    buf[len] = 0;
    char *end;
    errno = 0;
    const long v = strtol(buf, &end, 10);
    if (*end != 0)
        return fail(p, p->line, "'%s' is not a %s index", buf, kind);
    if (v == 0)
        return fail(p, p->line, "%s index 0 (OBJ counts from 1)", kind);
    if (errno == ERANGE || v > INT32_MAX || v < -(long)INT32_MAX)
        return fail(p, p->line, "%s index %s is out of range", kind, buf);
    if (v < 0) { /* relative to the last one defined */
        if ((size_t)(-v) > count)
            return fail(p, p->line, "%s index %ld reaches before the first (only %zu so far)", kind, v, count);
        *out = (int32_t)((long)count + v);
    } else {
        *out = (int32_t)(v - 1); /* checked against the final count later */
    }
    return 0;
}

static int read_face(parser *p)
{
    char t[TOKEN_MAX];
    const uint32_t start = (uint32_t)p->corners.n;
    uint32_t n = 0;
    for (;;) {
        const int r = token(p, t);
        if (r == -1)
            return fail(p, p->line, "face vertex too long");
        if (r == -2)
            return fail(p, p->line, "binary data (a NUL byte) in a face");
        if (r == 0)
            break;
        /* v, v/vt, v//vn or v/vt/vn */
        const char *s1 = strchr(t, '/');
        corner c = {0, -1};
        if (parse_index(p, t, s1 ? (size_t)(s1 - t) : strlen(t), p->pos.n, "vertex", &c.v))
            return -1;
        if (s1) {
            const char *s2 = strchr(s1 + 1, '/');
            if (s2 && s2[1] != 0 && parse_index(p, s2 + 1, strlen(s2 + 1), p->nrm.n, "normal", &c.vn))
                return -1;
            if (s2 && s2[1] == 0)
                return fail(p, p->line, "'%s': a '/' with no normal index after it", t);
        }
        if (vec_push(&p->corners, &c))
            return fail(p, p->line, "out of memory");
        n++;
    }
    if (n < 3)
        return fail(p, p->line, "a face needs at least 3 vertices, this one has %u", n);
    if (vec_push(&p->face_start, &start) || vec_push(&p->face_line, &p->line))
        return fail(p, p->line, "out of memory");
    return 0;
}

static int parse(parser *p)
{
    char kw[TOKEN_MAX];
    advance(p);
    p->line = 1;
    while (p->c != EOF) {
        const int r = token(p, kw);
        if (r == -2)
            return fail(p, p->line, "binary data (a NUL byte): not an OBJ text file");
        if (r == 1) {
            if (!strcmp(kw, "v")) {
                double v[3];
                if (read_numbers(p, "v", 3, v) || vec_push(&p->pos, v))
                    return -1;
            } else if (!strcmp(kw, "vn")) {
                double v[3];
                if (read_numbers(p, "vn", 3, v) || vec_push(&p->nrm, v))
                    return -1;
            } else if (!strcmp(kw, "vt")) {
                p->info->file_texcoords++;
                skip_line(p);
            } else if (!strcmp(kw, "f")) {
                if (read_face(p))
                    return -1;
            } else {
                skip_line(p); /* o, g, s, usemtl, mtllib, l, p and the rest */
            }
        } else if (r == -1) {
            skip_line(p); /* a very long unknown keyword: pass it over too */
        }
        skip_line(p); /* a comment, or nothing */
        if (p->c == '\n') {
            p->line++;
            advance(p);
        }
    }
    p->info->lines = p->line;
    return 0;
}

/* ---- building the mesh ------------------------------------------------------------------ */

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

int obj_read(FILE *f, const char *name, const obj_options *opt, host_mesh *out, obj_info *info, char *err,
             size_t errlen)
{
    obj_info local;
    if (!info)
        info = &local;
    memset(info, 0, sizeof *info);
    memset(out, 0, sizeof *out);
    parser p = {f, name, 0, 0, err, errlen, {0, 0, 0, sizeof(double[3])}, {0, 0, 0, sizeof(double[3])},
                {0, 0, 0, sizeof(corner)}, {0, 0, 0, sizeof(uint32_t)}, {0, 0, 0, sizeof(uint32_t)}, info};
    int rc = parse(&p);
    if (rc == 0 && ferror(f))
        rc = fail(&p, p.line, "read error: %s", strerror(errno));
    const double (*pos)[3] = p.pos.p;
    const double (*nrm)[3] = p.nrm.p;
    corner *cs = p.corners.p;
    const uint32_t *fs = p.face_start.p, *fl = p.face_line.p;
    const size_t nf = p.face_start.n, nc = p.corners.n;
    info->file_vertices = (uint32_t)p.pos.n;
    info->file_normals = (uint32_t)p.nrm.n;
    info->file_faces = (uint32_t)nf;
    if (rc == 0 && p.pos.n == 0)
        rc = fail(&p, p.line, "no vertices");
    if (rc == 0 && nf == 0)
        rc = fail(&p, p.line, "no faces");
    int all_vn = 1;
    for (size_t k = 0; rc == 0 && k < nf; k++) {
        const size_t end = k + 1 < nf ? fs[k + 1] : nc;
        for (size_t i = fs[k]; i < end; i++) {
            if (cs[i].v < 0 || (size_t)cs[i].v >= p.pos.n)
                rc = fail(&p, fl[k], "vertex index %d is out of range (the file has %zu vertices)", cs[i].v + 1, p.pos.n);
            else if (cs[i].vn >= 0 && (size_t)cs[i].vn >= p.nrm.n)
                rc = fail(&p, fl[k], "normal index %d is out of range (the file has %zu normals)", cs[i].vn + 1, p.nrm.n);
            all_vn &= cs[i].vn >= 0;
            if (rc)
                break;
        }
    }
    /* bounding box and fit */
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; rc == 0 && i < p.pos.n; i++)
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
                    rc = fail(&p, p.line, "coordinates reach %g; without fitting they must stay within +-%g "
                              "(the q16_16 range)", fmax(fabs(lo[a]), fabs(hi[a])), COORD_LIMIT);
        }
    }
    shade_vec3 *fixed = rc == 0 ? malloc(p.pos.n * sizeof *fixed) : NULL;
    uint32_t *weld = rc == 0 ? malloc(p.pos.n * sizeof *weld) : NULL;
    if (rc == 0 && (!fixed || !weld))
        rc = fail(&p, p.line, "out of memory");
    hmap h = {0, 0, 0};
    if (rc == 0 && hmap_init(&h, p.pos.n))
        rc = fail(&p, p.line, "out of memory");
    for (size_t i = 0; rc == 0 && i < p.pos.n; i++) {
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
        rc = fail(&p, p.line, "out of memory");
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
        around_start = calloc(p.pos.n + 1, sizeof *around_start);
        around = malloc(nc * sizeof *around);
        if (!around_start || !around)
            rc = fail(&p, p.line, "out of memory");
        /* each face once per vertex, however often the face names the vertex */
        uint32_t *last = rc == 0 ? malloc(p.pos.n * sizeof *last) : NULL;
        if (rc == 0 && !last)
            rc = fail(&p, p.line, "out of memory");
        for (size_t i = 0; last && i < p.pos.n; i++)
            last[i] = UINT32_MAX;
        for (size_t k = 0; rc == 0 && k < nf; k++)
            for (size_t i = fs[k]; i < (k + 1 < nf ? fs[k + 1] : nc); i++) {
                const uint32_t w = weld[cs[i].v];
                if (last[w] != (uint32_t)k)
                    around_start[w + 1]++, last[w] = (uint32_t)k;
            }
        for (size_t i = 0; rc == 0 && i < p.pos.n; i++)
            around_start[i + 1] += around_start[i];
        uint32_t *fill = rc == 0 ? calloc(p.pos.n, sizeof *fill) : NULL;
        for (size_t i = 0; fill && i < p.pos.n; i++)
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
    vec vpos = {0, 0, 0, sizeof(shade_vec3)}, vnrm = {0, 0, 0, sizeof(shade_vec3_q14)};
    vec idx = {0, 0, 0, sizeof(uint16_t)}, starts = {0, 0, 0, sizeof(uint32_t)};
    vec vsrc = {0, 0, 0, sizeof(uint32_t)}; /* the (welded) file vertex each one comes from */
    hmap vh = {0, 0, 0};
    if (rc == 0 && hmap_init(&vh, nc))
        rc = fail(&p, p.line, "out of memory");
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
                if (vec_push(&vpos, &fixed[w]) || vec_push(&vnrm, &n) || vec_push(&vsrc, &w))
                    rc = fail(&p, fl[k], "out of memory");
                if (vpos.n > SHADE_MAX_VERTICES)
                    rc = fail(&p, fl[k], "the mesh needs more than %u vertices (after splitting by normal); "
                              "the renderer's 16-bit indices take at most %u", SHADE_MAX_VERTICES, SHADE_MAX_VERTICES);
            }
            corner_vertex[i] = vi;
        }
        /* polygons, with faces over the limit as a fan */
        const size_t n = end - fs[k];
        if (rc == 0 && n <= SHADE_MAX_POLY_VERTS) {
            const uint32_t st = (uint32_t)idx.n;
            rc = vec_push(&starts, &st) ? fail(&p, fl[k], "out of memory") : 0;
            for (size_t i = fs[k]; rc == 0 && i < end; i++) {
                const uint16_t v16 = (uint16_t)corner_vertex[i];
                rc = vec_push(&idx, &v16) ? fail(&p, fl[k], "out of memory") : 0;
            }
            info->poly_size_count[n]++;
        } else if (rc == 0) {
            info->fan_split++;
            for (size_t i = fs[k] + 1; rc == 0 && i + 1 < end; i++) {
                const uint32_t st = (uint32_t)idx.n;
                const uint16_t tri[3] = {(uint16_t)corner_vertex[fs[k]], (uint16_t)corner_vertex[i], (uint16_t)corner_vertex[i + 1]};
                rc = vec_push(&starts, &st) || vec_push(&idx, &tri[0]) || vec_push(&idx, &tri[1]) || vec_push(&idx, &tri[2])
                         ? fail(&p, fl[k], "out of memory") : 0;
                info->poly_size_count[3]++;
            }
        }
        if (rc == 0 && starts.n > (1u << 24))
            rc = fail(&p, fl[k], "more than %u polygons", 1u << 24);
    }
    hmap_free(&vh);
    if (rc == 0) {
        const uint32_t st = (uint32_t)idx.n;
        vec_push(&starts, &st);
        out->positions = vpos.p;
        out->normals = vnrm.p;
        out->indices = idx.p;
        out->poly_start = starts.p;
        out->mesh = (shade_mesh){out->positions, out->normals, out->indices, out->poly_start,
                                 (uint32_t)vpos.n, (uint32_t)starts.n - 1, 0};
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
            rc = fail(&p, p.line, "out of memory");
        if (rc == 0 && shade_mesh_check(&out->mesh) != 0)
            rc = fail(&p, p.line, "internal error: the converted mesh does not check out");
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
    free(p.pos.p);
    free(p.nrm.p);
    free(p.corners.p);
    free(p.face_start.p);
    free(p.face_line.p);
    return rc;
}

int obj_load(const char *path, const obj_options *opt, host_mesh *out, obj_info *info, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        memset(out, 0, sizeof *out);
        return -1;
    }
    const int rc = obj_read(f, path, opt, out, info, err, errlen);
    fclose(f);
    return rc;
}
