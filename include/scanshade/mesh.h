/* scanshade/mesh.h - indexed polygon meshes and the textbook vertex normals.
 *
 * A mesh is const data (flash on a device): q16_16 positions (or, quantised, q1_15 fractions
 * of one extent: half the flash), q2_14 unit vertex normals and polygons of 3 to
 * SHADE_MAX_POLY_VERTS vertex indices. Polygons are front-facing when their
 * vertices run counter-clockwise seen from outside. Concave polygons fill by the even-odd rule.
 */
#ifndef SCANSHADE_MESH_H
#define SCANSHADE_MESH_H

#include <stddef.h>
#include "scanshade/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most vertices a polygon may have. The clipper keeps a few polygons of this size on the
 * stack, so a build for a very small MCU may lower it (-DSHADE_MAX_POLY_VERTS=8). */
#ifndef SHADE_MAX_POLY_VERTS
#define SHADE_MAX_POLY_VERTS 32
#endif
#define SHADE_MAX_VERTICES 65535u

typedef struct shade_mesh {
    const shade_vec3 *positions;    /* vertex_count entries; NULL for a quantised mesh */
    const shade_vec3_q14 *normals;  /* vertex_count unit vertex normals */
    const shade_vec3_q14 *face_normals; /* polygon_count unit face normals from
                                       shade_face_normals, or NULL: flat shading then finds
                                       each drawn polygon's every frame (the same values) */
    const int32_t *face_offsets;    /* with face_normals: polygon_count plane offsets from
                                       shade_face_offsets, or NULL. Together they let the
                                       renderer find a triangle mesh's back faces before it
                                       projects a vertex, and leave the vertices that only
                                       back faces hold unprojected (about half a closed mesh's) */
    const uint16_t *indices;        /* the polygons' vertex indices, one polygon after another */
    const uint32_t *poly_start;     /* polygon_count + 1 offsets into indices, or NULL when every
                                       polygon has poly_size vertices */
    uint32_t vertex_count;
    uint32_t polygon_count;
    uint8_t poly_size;              /* used when poly_start is NULL */
    /* A quantised mesh (positions NULL): vertex v is at positions_q15[v] * extent_q16, each
     * coordinate a q1_15 fraction of the extent, which is in (0, 256]. The renderer folds the
     * extent into the object's transform, so drawing one costs nothing more. */
    const shade_vec3_q15 *positions_q15;
    shade_q16 extent_q16;
} shade_mesh;

static inline uint32_t shade_mesh_poly_first(const shade_mesh *m, uint32_t p)
{
    return m->poly_start ? m->poly_start[p] : p * m->poly_size;
}

static inline uint32_t shade_mesh_poly_count(const shade_mesh *m, uint32_t p)
{
    return m->poly_start ? m->poly_start[p + 1] - m->poly_start[p] : m->poly_size;
}

/* 0 when the mesh is usable: pointers set (positions, or positions_q15 with an extent, not
 * both), sizes in 3..SHADE_MAX_POLY_VERTS, offsets rising,
 * indices below vertex_count. Otherwise the number of the first bad polygon plus one, or
 * UINT32_MAX for a bad header. */
uint32_t shade_mesh_check(const shade_mesh *m);

/* Unit face normal by Newell's method (any planar or near-planar polygon), q2_14.
 * Returns 0, or -1 (and a zero vector) for a polygon of zero area. */
int shade_face_normal(const shade_mesh *m, uint32_t polygon, shade_vec3_q14 *out);

/* The unit face normals flat shading lights, q2_14, one per polygon into out (a zero vector
 * for a polygon of zero area): exactly what the renderer finds for a drawn polygon every frame
 * when mesh->face_normals is NULL (Newell's sum scaled by the reciprocal root), so a frame is
 * the same with them or without. Stored, they cost 6 bytes a polygon and spare each drawn
 * flat polygon about 400 instructions a frame (x86, the benchmark's sphere). */
void shade_face_normals(const shade_mesh *m, shade_vec3_q14 *out);

/* Each polygon's plane offset for finding back faces ahead, one per polygon into out, from
 * its unit face normal n (normals[p], as shade_face_normals gives it) and its first vertex p0
 * in the mesh's own units (q16_16, or a quantised mesh's q1_15): ceil((2 |p0|_1 - n . p0) /
 * 2^16), so that the eye e lies behind the plane whenever n . e + 2^16 offset + 2 |e|_1 < 0
 * (the 2 |.|_1 terms take the normal's rounding, within 1.5 of each component). A triangle
 * then needs neither its vertices nor a product with them. 4 bytes a polygon. */
void shade_face_offsets(const shade_mesh *m, const shade_vec3_q14 *normals, int32_t *out);

/* The textbook vertex normal: the normalised sum of the unit normals of the polygons that
 * share the vertex. `sum` is caller scratch of vertex_count entries (int32 x3, q2_14 sums
 * saturate only past 131071 faces on one vertex); writes vertex_count normals to `out`.
 * A vertex no face touches gets (0, 0, 0). */
typedef struct shade_normal_sum { int32_t x, y, z; } shade_normal_sum;
void shade_vertex_normals(const shade_mesh *m, shade_normal_sum *sum, shade_vec3_q14 *out);

#ifdef __cplusplus
}
#endif

#endif
