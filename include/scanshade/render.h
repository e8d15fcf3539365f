/* scanshade/render.h - the scanline renderer.
 *
 * Usage (the caller owns all memory):
 *
 *     shade_target t = {.width = 320, .height = 240, .format = SHADE_RGB565, .sink = &sink};
 *     size_t bytes;
 *     shade_measure(&scene, &t, &bytes);            // exactly what this frame needs
 *     void *work = malloc(bytes);                   // or a static array on a device
 *     shade_status s = shade_render(&scene, &t, work, bytes, &stats);
 *
 * The work area holds a vertex cache (screen position, depth and intensity or normal per
 * vertex), the polygons in order of their top scanline, one row of pixels, one row of depth
 * (uint16 q0_16) and the active edge list. There is no framebuffer. Edges take whatever space
 * is left; a render that would need more active edges than fit returns SHADE_ERR_EDGES before
 * any row is sent, with the number needed in stats.edges_needed, so a caller can size the work
 * area for the scenes it draws: shade_measure finds that size without a work area, and a
 * dry run (sink NULL) with one finds it too.
 */
#ifndef SCANSHADE_RENDER_H
#define SCANSHADE_RENDER_H

#include <stddef.h>
#include "scanshade/light.h"
#include "scanshade/mesh.h"
#include "scanshade/sink.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SHADE_MAX_OBJECTS 16
#define SHADE_MAX_SIZE 4096 /* largest width and height */

typedef enum shade_shading { SHADE_FLAT = 0, SHADE_GOURAUD = 1, SHADE_PHONG = 2 } shade_shading;

typedef enum shade_status {
    SHADE_OK = 0,
    SHADE_ERR_ARGS = -1,  /* a NULL pointer, a size out of range, a bad camera or light */
    SHADE_ERR_MESH = -2,  /* shade_mesh_check failed for an object */
    SHADE_ERR_WORK = -3,  /* work area smaller than the fixed part needs */
    SHADE_ERR_EDGES = -4, /* not enough room for the active edges: see stats.edges_needed */
    SHADE_ERR_SINK = -5   /* a sink callback returned non-zero */
} shade_status;

typedef struct shade_object {
    const shade_mesh *mesh;
    shade_transform model;  /* model -> world */
    shade_material material;
} shade_object;

#define SHADE_NO_CULL 1u      /* draw back faces too */
#define SHADE_LOCAL_VIEWER 2u /* specular with V towards the eye, not (0, 0, 1) */

typedef struct shade_scene {
    const shade_object *objects;
    uint8_t object_count;
    const shade_light *lights;
    uint8_t light_count;
    shade_rgb ambient;      /* Ia */
    uint8_t background[3];  /* r, g, b of pixels no polygon covers */
    shade_camera camera;
    shade_shading shading;
    uint32_t flags;         /* SHADE_NO_CULL | SHADE_LOCAL_VIEWER */
} shade_scene;

typedef struct shade_target {
    uint16_t width, height;
    shade_format format;
    const shade_sink *sink; /* NULL: a dry run that only fills the stats */
} shade_target;

typedef struct shade_stats {
    uint32_t polygons_drawn;  /* reached the rasteriser */
    uint32_t polygons_culled; /* back faces */
    uint32_t polygons_clipped;/* crossed the near plane or the guard band */
    uint32_t polygons_skipped;/* degenerate, or wholly off screen */
    uint32_t pixels_covered;  /* distinct pixels some polygon wrote */
    uint32_t span_pixels;     /* pixels visited by spans: equals pixels_covered when nothing
                                 overlaps, so shared edges are filled exactly once */
    uint32_t spans;           /* spans filled (at least one pixel each) */
    uint32_t edges_needed;    /* most active edges on any scanline */
    uint32_t edge_capacity;   /* how many fitted in the work area */
} shade_stats;

typedef struct shade_work_dims {
    uint16_t width, height;
    uint32_t vertices;    /* all objects together */
    uint32_t polygons;
    uint32_t edges;       /* active edges to make room for */
    uint8_t objects;
    shade_shading shading;
    shade_format format;
    uint32_t drawn;       /* polygons drawn to make room for (stats.polygons_drawn), at most polygons */
} shade_work_dims;

/* Bytes of work area for these dimensions. */
size_t shade_work_size(const shade_work_dims *d);

/* Fills d for a scene at a size; d->edges and d->drawn are the worst case: every polygon drawn,
 * with its edges plus five per polygon that clipping may add (always enough; a dry run usually
 * finds far fewer: set d->edges = stats.edges_needed and d->drawn = stats.polygons_drawn). */
void shade_scene_dims(const shade_scene *s, uint16_t width, uint16_t height, shade_format format,
                      shade_work_dims *d);

/* The bytes of work area shade_render needs for s into t, exactly: the fixed parts from the
 * scene and the most active records any row holds, found by the renderer's own polygon
 * assembly with each polygon's vertices projected where it is met (no work area; about 5 KB
 * of stack; height / 64 passes over the polygons, so it costs a few renders' vertex passes).
 * SHADE_ERR_ARGS / SHADE_ERR_MESH as shade_render; SHADE_ERR_EDGES (with *work_bytes still
 * set) when a row needs more records than any work area holds (65534). */
shade_status shade_measure(const shade_scene *s, const shade_target *t, size_t *work_bytes);

/* Renders one frame through t->sink. `work` must be 8-byte aligned. `stats` may be NULL. */
shade_status shade_render(const shade_scene *s, const shade_target *t, void *work,
                          size_t work_bytes, shade_stats *stats);

const char *shade_status_text(shade_status s);

/* Spinning objects: out[i] is in[i] turned by turns_q16 (1/65536 turns) about its own
 * vertical axis, the turn applied before its own rotation. out may be in. A frame k of N
 * steps of a turn takes turns_q16 = (k % N) * 65536 / N; k = N is the object as it was. */
void shade_turn_objects(shade_object *out, const shade_object *in, uint8_t count, uint32_t turns_q16);

#ifdef __cplusplus
}
#endif

#endif
