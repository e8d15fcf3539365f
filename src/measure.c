/* measure.c - the exact work area a frame needs, found without one.
 *
 * The size of the work area is fixed by the scene (vertex cache, rows) except for the pool,
 * which holds the list of the polygons drawn and the most active records any one row has. A
 * render finds that number in its polygon pass from the vertex cache; here there is no cache,
 * so each polygon's vertices are projected again where it is met, into a one-polygon mesh
 * that the renderer's own assembly (shade__build_polygon) and row count (shade__poly_rows)
 * then take, so the answer is the render's by construction. The per-row counts are kept for
 * MEASURE_ROWS rows at a time on the stack, and the polygons are visited once per such band:
 * O(1) memory at the price of height / MEASURE_ROWS passes.
 */
#include "frame.h"

#define MEASURE_ROWS 64

/* What the renderer's assembly reads, for one object: a frame whose scene has just that
 * object, its mesh a single polygon that polygon_rows() fills in, and a vertex cache of that
 * polygon's vertices. */
typedef struct single {
    frame g;
    shade_scene scene;
    shade_object object;
    shade_mesh mesh;
    shade_vec3 pos[SHADE_MAX_POLY_VERTS];
    uint16_t idx[SHADE_MAX_POLY_VERTS];
    vcache vc[SHADE_MAX_POLY_VERTS];
} single;

static void single_init(single *one, const frame *f, uint8_t i, objstate *o)
{
    one->g = *f;
    one->scene = *f->s;
    one->object = f->s->objects[i];
    one->object.mesh = &one->mesh;
    one->scene.objects = &one->object;
    one->scene.object_count = 1;
    one->g.s = &one->scene;
    one->g.obj = o;
    one->g.vc = one->vc;
    for (unsigned k = 0; k < SHADE_MAX_POLY_VERTS; k++)
        one->idx[k] = (uint16_t)k;
    one->mesh = (shade_mesh){.positions = one->pos, .normals = f->s->objects[i].mesh->normals, .indices = one->idx,
                             .polygon_count = 1};
}

/* Builds polygon p of mesh m as the renderer would (culled, skipped or drawn, clipped) and
 * returns the records it holds and its rows, or 0 (-1: drawn without one, shade__poly_rows). */
static int32_t polygon_rows(single *one, const shade_mesh *m, uint32_t p, int32_t *top, int32_t *bottom)
{
    const uint32_t first = shade_mesh_poly_first(m, p), count = shade_mesh_poly_count(m, p);
    for (uint32_t k = 0; k < count; k++) {
        one->pos[k] = shade__mesh_point(m, m->indices[first + k]); /* as the folded transform takes it */
        shade__vertex_place(&one->g, one->g.obj, one->pos[k], &one->vc[k]);
    }
    one->mesh.vertex_count = count;
    one->mesh.poly_size = (uint8_t)count;
    pvert pv[CLIP_VERTS];
    unsigned n;
    int clipped;
    const int r = shade__build_polygon(&one->g, 0, 0, 0, pv, &n, &clipped);
    if (r == BUILD_CULLED)
        return 0;
    /* a triangle mesh's triangle unclipped is one the polygon pass takes straight from the cache */
    return shade__poly_rows(&one->g, pv, n, r, shade__triangle_mesh(m) && !clipped, top, bottom);
}

shade_status shade_measure(const shade_scene *s, const shade_target *t, size_t *work_bytes)
{
    if (!work_bytes)
        return SHADE_ERR_ARGS;
    *work_bytes = 0;
    frame f;
    shade_work_dims d;
    const shade_status started = shade__frame_start(&f, s, t, &d);
    if (started != SHADE_OK)
        return started;
    uint32_t most = 0, drawn = 0;
    for (int32_t y0 = 0; y0 < f.h; y0 += MEASURE_ROWS) {
        const int32_t y1 = y0 + MEASURE_ROWS < f.h ? y0 + MEASURE_ROWS : f.h; /* rows y0 .. y1 - 1 */
        int32_t delta[MEASURE_ROWS + 1] = {0};
        for (uint8_t i = 0; i < s->object_count; i++) {
            objstate o;
            shade__object_setup_one(&f, &s->objects[i], &o);
            single one;
            single_init(&one, &f, i, &o);
            const shade_mesh *m = s->objects[i].mesh;
            const int face_cull = o.face_cull && shade__triangle_mesh(m); /* as the polygon pass */
            for (uint32_t p = 0; p < m->polygon_count; p++) {
                if (face_cull && shade__face_away(&o, m, p))
                    continue;
                int32_t top, bottom;
                const int32_t recs = polygon_rows(&one, m, p, &top, &bottom);
                drawn += y0 == 0 && recs != 0; /* in the drawn list, counted in the first band */
                if (recs <= 0 || bottom < y0 || top >= y1) /* -1: a tiny one holds no record */
                    continue;
                delta[(top > y0 ? top : y0) - y0] += recs;
                delta[(bottom < y1 - 1 ? bottom : y1 - 1) - y0 + 1] -= recs;
            }
        }
        int64_t active = 0;
        for (int32_t y = 0; y < y1 - y0; y++) {
            active += delta[y];
            most = active > most ? (uint32_t)active : most;
        }
    }
    d.edges = most;
    d.drawn = drawn;
    *work_bytes = shade_work_size(&d);
    return most > NIL - 1u ? SHADE_ERR_EDGES : SHADE_OK;
}
