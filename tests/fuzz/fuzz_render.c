/* fuzz_render.c - libFuzzer: a scene from the input's bytes (a mesh of up to 24 vertices and
 * 16 polygons, its positions near the origin or anywhere in q16_16, quantised or not, its
 * normals any 16-bit triples, indices now and then out of range; one to three objects of it,
 * each with its rotation, scale, move and material; up to four lights; the camera), rendered
 * in any mode and format at up to 80x60 into exactly the work area shade_measure asks for
 * (so ASan sees a byte past it). Checked: a mesh the render takes passes shade_mesh_check; shade_render succeeds in
 * the measured bytes; the sink gets each row once, in order, at the frame's width; and the
 * frame is byte for byte the same with the mesh's stored face normals and plane offsets
 * (which find back faces ahead) as without them. Under UBSan any undefined step stops it. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "scanshade/render.h"
#include "scanshade/mesh.h"
#include "scanshade/sink.h"

typedef struct rd {
    const uint8_t *p;
    size_t n;
} rd;
static uint32_t take(rd *r, unsigned k)
{
    uint32_t v = 0;
    for (unsigned i = 0; i < k; i++) {
        v = v << 8 | (r->n ? *r->p : 0);
        if (r->n)
            r->p++, r->n--;
    }
    return v;
}

typedef struct cap {
    uint16_t w, h;
    unsigned bpp;
    uint8_t *img;
    int next;
    int bad;
} cap;
static int begin(void *u, uint16_t w, uint16_t h, shade_format f)
{
    cap *c = u;
    if (w != c->w || h != c->h || shade_format_bytes(f) != c->bpp)
        c->bad = 1;
    c->next = 0;
    return 0;
}
static int row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    cap *c = u;
    if (y != c->next || w != c->w || y >= c->h) {
        c->bad = 2;
        return 0;
    }
    memcpy(c->img + (size_t)y * w * c->bpp, px, (size_t)w * c->bpp);
    c->next++;
    return 0;
}
static int end(void *u)
{
    cap *c = u;
    if (c->next != c->h)
        c->bad = 3;
    return 0;
}

static shade_status go(const shade_scene *s, const shade_target *t0, cap *c, shade_stats *st)
{
    shade_sink sk = {c, begin, row, end};
    shade_target t = *t0;
    t.sink = &sk;
    size_t bytes = 0;
    const shade_status ms = shade_measure(s, &t, &bytes);
    if (ms != SHADE_OK)
        return ms;
    void *work = malloc(bytes ? bytes : 1);
    const shade_status rs = shade_render(s, &t, work, bytes, st);
    free(work);
    if (rs != SHADE_OK) {
        fprintf(stderr, "measure said %zu bytes but render gave %d\n", bytes, rs);
        abort();
    }
    if (c->bad) {
        fprintf(stderr, "rows wrong: %d\n", c->bad);
        abort();
    }
    return rs;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rd r = {data, size};
    const uint32_t cfg = take(&r, 4);
    const shade_shading mode = (shade_shading)(cfg % 3);
    const shade_format fmt = (shade_format)(1 + (cfg >> 2) % 3);
    const uint16_t w = (uint16_t)(1 + (cfg >> 4) % 80), h = (uint16_t)(1 + (cfg >> 11) % 60);
    const int raw = cfg >> 17 & 1, quant = cfg >> 18 & 1, nocull = cfg >> 19 & 1;
    const unsigned nv = 1 + take(&r, 1) % 24;
    shade_vec3 pos[24];
    shade_vec3_q15 q15[24];
    shade_vec3_q14 nrm[24];
    for (unsigned i = 0; i < nv; i++) {
        if (raw) {
            pos[i].x = (int32_t)take(&r, 4), pos[i].y = (int32_t)take(&r, 4), pos[i].z = (int32_t)take(&r, 4);
        } else { /* within a few units of the origin, in 1/256 */
            pos[i].x = (int32_t)(int16_t)take(&r, 2) * 256, pos[i].y = (int32_t)(int16_t)take(&r, 2) * 256;
            pos[i].z = (int32_t)(int16_t)take(&r, 2) * 256;
        }
        q15[i].x = (int16_t)(pos[i].x >> 16), q15[i].y = (int16_t)(pos[i].y >> 16),
        q15[i].z = (int16_t)(pos[i].z >> 16);
        nrm[i].x = (int16_t)take(&r, 2), nrm[i].y = (int16_t)take(&r, 2), nrm[i].z = (int16_t)take(&r, 2);
    }
    const unsigned np = 1 + take(&r, 1) % 16;
    uint16_t idx[16 * 8];
    uint32_t start[17];
    unsigned ni = 0;
    start[0] = 0;
    for (unsigned p = 0; p < np; p++) {
        const unsigned k = 3 + take(&r, 1) % 6;
        for (unsigned j = 0; j < k; j++)
            idx[ni++] = (uint16_t)(take(&r, 1) % (nv + 1)); /* now and then out of range */
        start[p + 1] = ni;
    }
    shade_mesh m;
    memset(&m, 0, sizeof m);
    if (quant) {
        m.positions_q15 = q15;
        m.extent_q16 = (shade_q16)(1 + take(&r, 3) % (256 << 16));
    } else {
        m.positions = pos;
    }
    m.normals = nrm;
    m.indices = idx;
    m.poly_start = start;
    m.vertex_count = nv;
    m.polygon_count = np;

    /* one to three objects of the mesh, each placed and lit by the bytes that follow */
    shade_object o[3];
    const unsigned no = 1 + (cfg >> 20 & 3) % 3;
    memset(o, 0, sizeof o);
    for (unsigned j = 0; j < no; j++) {
        o[j].mesh = &m;
        const uint32_t t1 = take(&r, 2), t2 = take(&r, 2), t3 = take(&r, 2);
        shade_mat3 a = shade_mat3_rotate(0, t1 << 4), b = shade_mat3_rotate(1, t2 << 4),
                   c3 = shade_mat3_rotate(2, t3 << 4);
        shade_mat3 ab = shade_mat3_mul(&a, &b);
        o[j].model.rot = shade_mat3_mul(&ab, &c3);
        o[j].model.scale = (shade_q16)(1 + take(&r, 3));
        o[j].model.move.x = (int32_t)take(&r, 4) >> (take(&r, 1) % 24);
        o[j].model.move.y = (int32_t)take(&r, 4) >> (take(&r, 1) % 24);
        o[j].model.move.z = -(int32_t)(take(&r, 4) >> (take(&r, 1) % 24 + 1));
        o[j].material.colour.r = (shade_q16)take(&r, 3), o[j].material.colour.g = (shade_q16)take(&r, 3);
        o[j].material.colour.b = (shade_q16)take(&r, 3);
        o[j].material.ambient = (shade_q16)take(&r, 3), o[j].material.diffuse = (shade_q16)take(&r, 3);
        o[j].material.specular = (shade_q16)take(&r, 3);
        o[j].material.shininess = (uint16_t)take(&r, 2);
    }

    shade_light L[SHADE_MAX_LIGHTS];
    const unsigned nl = take(&r, 1) % (SHADE_MAX_LIGHTS + 1);
    for (unsigned i = 0; i < nl; i++) {
        L[i].kind = take(&r, 1) & 1 ? SHADE_LIGHT_POINT : SHADE_LIGHT_DIRECTIONAL;
        L[i].vec.x = (int32_t)take(&r, 4), L[i].vec.y = (int32_t)take(&r, 4), L[i].vec.z = (int32_t)take(&r, 4);
        L[i].colour.r = (shade_q16)take(&r, 3), L[i].colour.g = (shade_q16)take(&r, 3),
        L[i].colour.b = (shade_q16)take(&r, 3);
    }
    shade_scene s;
    memset(&s, 0, sizeof s);
    s.objects = o;
    s.object_count = (uint8_t)no;
    s.lights = L;
    s.light_count = (uint8_t)nl;
    s.ambient.r = s.ambient.g = s.ambient.b = (shade_q16)take(&r, 3);
    s.camera.view.rot = shade_mat3_rotate(1, take(&r, 2) << 4);
    s.camera.view.scale = 1 << 16;
    s.camera.view.move.x = (int32_t)take(&r, 2) * 256;
    s.camera.tan_half_x = (shade_q16)(take(&r, 3));
    s.camera.tan_half_y = (shade_q16)(take(&r, 3));
    s.camera.near = (shade_q16)(take(&r, 3));
    s.shading = mode;
    s.flags = nocull ? SHADE_NO_CULL : 0u;

    const shade_target t = {w, h, fmt, NULL};
    const unsigned bpp = shade_format_bytes(fmt);
    cap c1 = {w, h, bpp, calloc((size_t)w * h, bpp), 0, 0};
    shade_stats st1, st2;
    const shade_status s1 = go(&s, &t, &c1, &st1);
    if (s1 == SHADE_OK && shade_mesh_check(&m) == 0) { /* the same frame with the mesh's stored face data */
        shade_vec3_q14 fn[16];
        int32_t fo[16];
        shade_face_normals(&m, fn);
        shade_face_offsets(&m, fn, fo);
        shade_mesh m2 = m;
        m2.face_normals = fn;
        m2.face_offsets = fo;
        for (unsigned j = 0; j < no; j++)
            o[j].mesh = &m2;
        cap c2 = {w, h, bpp, calloc((size_t)w * h, bpp), 0, 0};
        const shade_status s2 = go(&s, &t, &c2, &st2);
        if (s2 != SHADE_OK || memcmp(c1.img, c2.img, (size_t)w * h * bpp) != 0) {
            fprintf(stderr, "frame differs with face data: %d\n", s2);
            abort();
        }
        free(c2.img);
    } else if (s1 == SHADE_OK) {
        abort(); /* render took a mesh its check refuses */
    }
    free(c1.img);
    return 0;
}
