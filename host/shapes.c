/* shapes.c - procedural meshes for the demo, the tests and the benchmark. */
#include "shapes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

shade_q16 shapes_q16(double v)
{
    /* saturate at the ends of the q16_16 range (and take NaN as 0) rather than overflow */
    const double s = v * 65536.0;
    return s != s ? 0 : s >= 2147483647.0 ? INT32_MAX : s <= -2147483648.0 ? INT32_MIN : (shade_q16)lround(s);
}

static int alloc_mesh(host_mesh *o, uint32_t nv, uint32_t np, uint32_t nidx, int ngons)
{
    memset(o, 0, sizeof *o);
    o->positions = calloc(nv, sizeof *o->positions);
    o->normals = calloc(nv, sizeof *o->normals);
    o->indices = calloc(nidx, sizeof *o->indices);
    o->poly_start = ngons ? calloc(np + 1u, sizeof *o->poly_start) : NULL;
    if (!o->positions || !o->normals || !o->indices || (ngons && !o->poly_start)) {
        shapes_free(o);
        return 0;
    }
    o->mesh.positions = o->positions;
    o->mesh.normals = o->normals;
    o->mesh.indices = o->indices;
    o->mesh.poly_start = o->poly_start;
    o->mesh.vertex_count = nv;
    o->mesh.polygon_count = np;
    o->mesh.poly_size = ngons ? 0 : 3;
    return 1;
}

void shapes_free(host_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->face_normals);
    free(m->face_offsets);
    free(m->indices);
    free(m->poly_start);
    memset(m, 0, sizeof *m);
}

int shapes_face_normals(host_mesh *o)
{
    free(o->face_normals);
    free(o->face_offsets);
    const uint32_t n = o->mesh.polygon_count ? o->mesh.polygon_count : 1;
    o->face_normals = calloc(n, sizeof *o->face_normals);
    o->face_offsets = calloc(n, sizeof *o->face_offsets);
    o->mesh.face_normals = o->face_normals;
    o->mesh.face_offsets = o->face_offsets;
    if (!o->face_normals || !o->face_offsets)
        return 0;
    shade_face_normals(&o->mesh, o->face_normals);
    shade_face_offsets(&o->mesh, o->face_normals, o->face_offsets);
    return 1;
}

int shapes_compute_normals(host_mesh *o)
{
    shade_normal_sum *sum = calloc(o->mesh.vertex_count, sizeof *sum);
    if (!sum)
        return 0;
    shade_vertex_normals(&o->mesh, sum, o->normals);
    free(sum);
    return shapes_face_normals(o);
}

static void set_pos(shade_vec3 *p, double x, double y, double z)
{
    p->x = shapes_q16(x);
    p->y = shapes_q16(y);
    p->z = shapes_q16(z);
}

int shapes_uv_sphere(host_mesh *o, unsigned stacks, unsigned sectors)
{
    const uint32_t nv = (stacks + 1) * (sectors + 1), np = 2 * sectors * (stacks - 1);
    if (stacks < 2 || sectors < 3 || nv > SHADE_MAX_VERTICES || !alloc_mesh(o, nv, np, 3 * np, 0))
        return 0;
    for (unsigned i = 0; i <= stacks; i++)
        for (unsigned j = 0; j <= sectors; j++) {
            const double phi = M_PI * i / stacks, theta = 2 * M_PI * j / sectors;
            set_pos(&o->positions[(sectors + 1) * i + j], sin(phi) * cos(theta), cos(phi),
                    sin(phi) * sin(theta));
        }
    uint32_t k = 0;
    for (unsigned i = 0; i < stacks; i++)
        for (unsigned j = 0; j < sectors; j++) {
            const uint16_t v00 = (uint16_t)((sectors + 1) * i + j), v01 = (uint16_t)(v00 + 1),
                           v10 = (uint16_t)(v00 + sectors + 1), v11 = (uint16_t)(v10 + 1);
            if (i > 0) {
                o->indices[k++] = v00;
                o->indices[k++] = v01;
                o->indices[k++] = v10;
            }
            if (i < stacks - 1) {
                o->indices[k++] = v01;
                o->indices[k++] = v11;
                o->indices[k++] = v10;
            }
        }
    return shapes_compute_normals(o);
}

int shapes_sphere(host_mesh *o, unsigned stacks, unsigned sectors)
{
    /* vertex 0: north pole, then (stacks - 1) rings of sectors, then the south pole */
    const uint32_t nv = (stacks - 1) * sectors + 2, np = 2 * sectors * (stacks - 1);
    if (stacks < 2 || sectors < 3 || nv > SHADE_MAX_VERTICES || !alloc_mesh(o, nv, np, 3 * np, 0))
        return 0;
    set_pos(&o->positions[0], 0, 1, 0);
    set_pos(&o->positions[nv - 1], 0, -1, 0);
    for (unsigned i = 1; i < stacks; i++)
        for (unsigned j = 0; j < sectors; j++) {
            const double phi = M_PI * i / stacks, theta = 2 * M_PI * j / sectors;
            set_pos(&o->positions[1 + (i - 1) * sectors + j], sin(phi) * cos(theta), cos(phi),
                    sin(phi) * sin(theta));
        }
#define RING(i, j) ((uint16_t)((i) == 0 ? 0 : (i) == stacks ? nv - 1 : 1 + ((i) - 1) * sectors + ((j) % sectors)))
    uint32_t k = 0;
    for (unsigned i = 0; i < stacks; i++)
        for (unsigned j = 0; j < sectors; j++) {
            if (i > 0) {
                o->indices[k++] = RING(i, j);
                o->indices[k++] = RING(i, j + 1);
                o->indices[k++] = RING(i + 1, j);
            }
            if (i < stacks - 1) {
                o->indices[k++] = RING(i, j + 1);
                o->indices[k++] = RING(i + 1, j + 1);
                o->indices[k++] = RING(i + 1, j);
            }
        }
#undef RING
    return shapes_compute_normals(o);
}

int shapes_torus(host_mesh *o, double R, double r, unsigned rings, unsigned sides)
{
    const uint32_t nv = rings * sides, np = rings * sides;
    if (rings < 3 || sides < 3 || nv > SHADE_MAX_VERTICES || !alloc_mesh(o, nv, np, 4 * np, 1))
        return 0;
    for (unsigned i = 0; i < rings; i++)
        for (unsigned j = 0; j < sides; j++) {
            const double u = 2 * M_PI * i / rings, v = 2 * M_PI * j / sides;
            set_pos(&o->positions[i * sides + j], (R + r * cos(v)) * cos(u), r * sin(v),
                    -(R + r * cos(v)) * sin(u));
        }
    uint32_t k = 0;
    for (unsigned i = 0; i < rings; i++)
        for (unsigned j = 0; j < sides; j++) {
            const unsigned i1 = (i + 1) % rings, j1 = (j + 1) % sides;
            o->poly_start[i * sides + j] = k;
            /* counter-clockwise seen from outside the tube */
            o->indices[k++] = (uint16_t)(i * sides + j);
            o->indices[k++] = (uint16_t)(i1 * sides + j);
            o->indices[k++] = (uint16_t)(i1 * sides + j1);
            o->indices[k++] = (uint16_t)(i * sides + j1);
        }
    o->poly_start[np] = k;
    return shapes_compute_normals(o);
}

int shapes_cube(host_mesh *o)
{
    static const uint16_t quads[6][4] = {
        {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5},
    };
    if (!alloc_mesh(o, 8, 6, 24, 1))
        return 0;
    for (unsigned v = 0; v < 8; v++)
        set_pos(&o->positions[v], (v & 1) ^ ((v >> 1) & 1) ? 1 : -1, (v & 2) ? 1 : -1,
                (v & 4) ? 1 : -1);
    for (unsigned q = 0; q < 6; q++) {
        o->poly_start[q] = 4 * q;
        memcpy(&o->indices[4 * q], quads[q], sizeof quads[q]);
    }
    o->poly_start[6] = 24;
    return shapes_compute_normals(o);
}
