/* shapes.h - procedural meshes (sphere, torus, cube) built in double precision on the host
 * and stored as the renderer's fixed-point mesh. The caller frees with shapes_free(). */
#ifndef SCANSHADE_HOST_SHAPES_H
#define SCANSHADE_HOST_SHAPES_H

#include "scanshade/mesh.h"

typedef struct host_mesh {
    shade_mesh mesh;        /* points into the arrays below */
    shade_vec3 *positions;
    shade_vec3_q14 *normals;
    shade_vec3_q14 *face_normals; /* the mesh's face_normals, or NULL */
    int32_t *face_offsets;        /* and its face_offsets, with them */
    uint16_t *indices;
    uint32_t *poly_start;   /* NULL for all-triangle meshes */
} host_mesh;

/* The benchmark's UV sphere: (stacks + 1) x (sectors + 1) vertices with the seam and the poles
 * duplicated, vertex (i, j) at index (sectors + 1) i + j, triangles (v00, v01, v10) for i > 0 and
 * (v01, v11, v10) for i < stacks - 1. Textbook vertex normals. */
int shapes_uv_sphere(host_mesh *out, unsigned stacks, unsigned sectors);
/* A closed sphere with one vertex per pole and no seam (so its textbook normals are smooth). */
int shapes_sphere(host_mesh *out, unsigned stacks, unsigned sectors);
/* A torus in the xz plane: ring radius R, tube radius r, quads. */
int shapes_torus(host_mesh *out, double R, double r, unsigned rings, unsigned sides);
/* A cube of half-size 1 with 8 shared vertices and 6 quads (textbook normals round its corners). */
int shapes_cube(host_mesh *out);
/* Fills out->mesh.normals with the textbook normals of the mesh's polygons, and gives it its
 * face normals (shapes_face_normals). 0 when out of memory. */
int shapes_compute_normals(host_mesh *out);
/* Gives out->mesh the face normals flat shading would find every frame (shade_face_normals),
 * in out->face_normals, and the plane offsets that find back faces ahead with them
 * (shade_face_offsets), in out->face_offsets. 0 when out of memory. */
int shapes_face_normals(host_mesh *out);
void shapes_free(host_mesh *m);

/* A double in q16_16, rounded to nearest, saturated to the range. */
shade_q16 shapes_q16(double v);

#endif
