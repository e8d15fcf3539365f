/* frame.h - the state one frame shares between the renderer's stages (private to src/ and its
 * unit tests).
 *
 * The stages, one file each, in the order the data flows:
 *   work.c    work-area layout and sizing
 *   vertex.c  vertex pass: eye space, projection, lighting, into the vertex cache
 *   clip.c    polygon assembly from the cache, and clipping in eye space when it must
 *   setup.c   polygon set-up: a triangle's planes, a tiny triangle's pixels, an n-gon's edges
 *   active.c  the active list: records in, stepped and out, scanline by scanline
 *   span.c    one row: every active polygon's spans, one loop per shading mode (and the
 *             shading of a tiny triangle's pixels)
 *   render.c  the frame, from the scene to the sink
 *
 * Formats (see fixed.h for the notation):
 *   screen x, y   q28_4 in int32 (pixel centres at 16 i + 8); the vertex cache keeps them as
 *                 int16 q12_4 offsets from the frame's centre, which the guard band allows
 *   depth         z16 = near / (-z_eye) in 1/65535 units (uint16 in the cache), stepped and
 *                 kept in the depth row as uint32 q16_16 of those units
 *   Gouraud       r, g, b in q8_16 display units (255 = full scale), q8_8 in the cache; for
 *                 RGB565 the raster takes them in the fields' own units instead (q5_16, q6_16,
 *                 q5_16: 31, 63, 31 = full scale), so a pixel is three shifts and no table
 *   Phong         unit normal q2_30 (q2_14 in the cache), eye position q16_16
 */
#ifndef SCANSHADE_FRAME_H
#define SCANSHADE_FRAME_H

#include "lighting.h"
#include "recip.h"
#include "scanshade/render.h"

#include <stddef.h> /* offsetof */
#include <string.h> /* memcpy, where the compiler has no may_alias */

#define MAX_ATTRS 6
#define CLIP_VERTS (SHADE_MAX_POLY_VERTS + 5) /* each of five planes adds at most one vertex */
#define NIL 0xFFFFu
#define INTENSITY_MAX (255 * SHADE_ONE_Q16)
/* Gouraud's values in the raster carry half an output step from set-up on, so that a pixel's
 * >> 16 rounds and no span adds it again. */
#define HALF_STEP 32768u

/* Cached screen coordinates are int16 offsets from the centre in q12_4, so a vertex the cache
 * holds must project within 2047 pixels of it: the cache band (GUARD_Q4). One outside it, or
 * behind the near plane, marks its polygons for the slow path through the clipper, which cuts
 * them only at the wider guard band (CLIP_PX from the centre): there a clipped edge's new end
 * is snapped far from the screen, where its rounding barely tilts the edge. Frames up to 4094
 * pixels lie inside the cache band; a 4096-pixel frame's last pixel centre (2047.5 pixels out)
 * too. */
#define GUARD_Q4 32752
#define CLIP_PX 8192
#define SCREEN_Q4_MAX (16 * CLIP_PX + 16)

/* Depth of a vertex, z16, kept inside [DEPTH_MIN, DEPTH_MAX] so that stepping never leaves the
 * depth row's range and 0 can mean "nothing here yet". */
#define DEPTH_MIN 2
#define DEPTH_MAX 65533

enum { CLIP_NEAR = 1, CLIP_LEFT = 2, CLIP_RIGHT = 4, CLIP_BOTTOM = 8, CLIP_TOP = 16 };

/* Per vertex, once a frame, in two arrays: where it lies on the screen (6 bytes), and what the
 * scene's mode interpolates from it (flat: nothing; Gouraud: the lit colour, 4 bytes; Phong:
 * the eye-space normal, 6 bytes), so that a vertex costs 6, 10 or 12 bytes. A vertex outside
 * the near plane or the guard band has x == VC_CLIPPED and its outcode bits in y. A vertex is
 * lit (Gouraud) or given its eye-space normal (Phong) only when a polygon that is drawn first
 * needs it: until then its attribute holds VC_UNLIT_RGB or VC_UNLIT_N, values neither can
 * take, so the back faces' and the off-screen vertices of a mesh are never lit. */
#define VC_CLIPPED INT16_MIN
/* Before the vertex pass places them, a vertex of a mesh whose back faces are found ahead
 * (vertex.c, face_pass) is marked: x VC_CLIPPED, y one of these (no outcode is 0). One that
 * only such faces hold stays unplaced: nothing reads it. */
#define VC_UNPLACED_Y 0
#define VC_NEEDED_Y 1
#define VC_UNLIT_RGB 0xFFFFFFFFu /* its top bits are never set in a lit colour */
#define VC_UNLIT_N INT16_MIN     /* below -1 in q2_14 */
typedef struct vcache {
    int16_t x, y;       /* q12_4, from the frame's centre */
    uint16_t z;         /* z16 */
} vcache;

/* A lit colour in the cache, one word: r and g in q8_3 display units (0 .. 2040, 11 bits
 * each), b in q8_2 (0 .. 1020, 10 bits), r in the low bits. That is 2 bytes a vertex less than
 * q8_8, for a rounding of 1/16 of a level (1/8 for blue, which the eye and luma weigh least),
 * below the output's own rounding to whole levels: the tests' 1/255 holds as before. An r of
 * 2047 never occurs, so all ones (VC_UNLIT_RGB) is no colour. */
static inline uint32_t vc_rgb_from_q16(uint32_t r_q16, uint32_t g_q16, uint32_t b_q16) /* q8_16, rounded */
{
    return (r_q16 + 4096u) >> 13 | ((g_q16 + 4096u) >> 13) << 11 | ((b_q16 + 8192u) >> 14) << 22;
}

/* Its fields (r and g q8_3, b q8_2), and the channels in q8_16. */
static inline uint32_t vc_rgb_r_q3(uint32_t rgb) { return rgb & 0x7FFu; }
static inline uint32_t vc_rgb_g_q3(uint32_t rgb) { return rgb >> 11 & 0x7FFu; }
static inline uint32_t vc_rgb_b_q2(uint32_t rgb) { return rgb >> 22; }
static inline uint32_t vc_rgb_r_q16(uint32_t rgb) { return vc_rgb_r_q3(rgb) << 13; }
static inline uint32_t vc_rgb_g_q16(uint32_t rgb) { return vc_rgb_g_q3(rgb) << 13; }
static inline uint32_t vc_rgb_b_q16(uint32_t rgb) { return vc_rgb_b_q2(rgb) << 14; }

/* What the illumination model's fast path (illum.h) reads, in the form it reads it: copied
 * into locals once per row for the pixel loops (through the row's byte and depth stores the
 * compiler must otherwise assume it changes and reload it), kept per object for vertices. */
typedef struct fast_lights {
    unsigned count;
    uint32_t shininess;
    uint32_t pow_zero;                 /* R.V up to this (q1_15) has a specular term of 0 */
    int32_t ambient[3];
    int32_t dir[SHADE_MAX_LIGHTS][3];  /* unit, q1_15 */
    int32_t diffuse[SHADE_MAX_LIGHTS][3], specular[SHADE_MAX_LIGHTS][3];
    uint8_t has_specular[SHADE_MAX_LIGHTS];
} fast_lights;

/* Per object, once a frame. */
typedef struct objstate {
    int64_t to_eye_q16[3][4]; /* view after model, scale folded in, then the move */
    int64_t eye_bias[3];      /* the move times 2^16, plus 2^15: the rounding and the move in
                                 one add (vertex.c) */
    int32_t to_eye32[3][3];   /* its rotation and scale again, when they fit 32 bits (eye32) */
    uint8_t eye32;
    shade_mat3 normal_rot;    /* its rotation part, for normals */
    int rigid;                /* normal_rot is a rotation: rotated unit normals stay unit */
    shade_lighting light;
    /* Phong's per-pixel fast path, when every light is directional and the viewer is at
     * infinity: the lights' unit directions in q1_15 */
    uint8_t phong_fast;
    int32_t dir_q15[SHADE_MAX_LIGHTS][3];
    uint32_t pow_zero;        /* pow_q15_zero_max(shininess), illum.h */
    fast_lights fl;           /* for vertices, when phong_fast */
    uint8_t fl_spec;          /* one of them has a specular term */
    uint8_t light_obj;        /* Gouraud, phong_fast, rigid, no specular term: the vertices are
                                 lit in the mesh's own space, by dir_obj (vertex.c) */
    int32_t dir_obj[SHADE_MAX_LIGHTS][3]; /* the lights' directions turned there, unit, q1_15 */
    uint32_t first_vertex;    /* into the vertex cache */
    uint32_t first_polygon;   /* into the bucket links */
    /* Back faces found before their vertices are placed (shade__face_away), when the mesh
     * stores its face normals and the transform is a rotation and a scale: */
    uint8_t face_cull;
    uint32_t facing_word;     /* its polygons' first word in the frame's facing bits */
    int32_t eye_obj[3];       /* the eye in the mesh's own units (shade__mesh_point's) */
    int64_t away_slack;       /* what the eye's error and size may add to a face's distance
                                 (frame.h, shade__face_away), q14 units */
} objstate;

/* A polygon vertex after assembly (and clipping), in the formats set-up takes. */
typedef struct pvert {
    int32_t x_q4, y_q4;      /* absolute screen position */
    uint32_t z;              /* q16_16 of z16, a whole z16 (the low 16 bits 0: setup.c) */
    int32_t a[MAX_ATTRS];
} pvert;

/* The x of an edge where it crosses a row's centre line, exactly: xq + rem / dy in q28_4,
 * stepped by a digital differential analyser (floor step plus remainder), so it never drifts
 * and two polygons sharing the edge see the same crossing on every row. */
typedef struct dda {
    int32_t xq;          /* floor of x, q28_4 */
    int32_t step;        /* floor of the step per row (16 q4 units of y), q28_4 */
    uint32_t rem, rstep; /* remainders, in [0, dy) */
    uint32_t dy;         /* the edge's height, q28_4, > 0 */
} dda;

/* A triangle's edge counted in pixels: the first pixel whose centre is at or right of the
 * edge's crossing of a row, ceil((x - 8) / 16), which is where a left edge starts its span and
 * a right edge ends it (the top-left rule's horizontal half). With x = xa + dx off / dy it is
 * (N + den - 1) / den rounded down, N = (xa - 8) dy + dx off and den = 16 dy, kept exactly as
 * p + e / den and stepped like the dda, so a span's bounds cost nothing per row.
 *
 * The remainder is kept biased, u = e + 2^32 - den, in [2^32 - den, 2^32): then e + estep
 * reaches den exactly when u + estep passes 2^32, so with u below p in one 64-bit number
 * (u, p as two words, low first) and estep below step in another, one 64-bit add steps the
 * pixel and the remainder and carries the extra pixel itself; only the remainder's wrap needs
 * the bias added back, which cannot carry (pdda_step). Callgrind, the sphere's frames: flat
 * 948,227 -> 896,461 instructions, Gouraud 1,391,574 -> 1,355,421 (the cost model's s 121.5
 * -> 113.2), the teapot's 3,879,699 -> 3,874,026; QEMU -icount: every board's within 0.4 %,
 * the an385's Gouraud 94.9 -> 94.8 instructions a covered pixel; the frames byte for byte the
 * same. */
typedef struct pdda {
    uint32_t u;          /* the remainder e in [0, den), biased: e + bias */
    int32_t p;           /* the pixel */
    uint32_t estep;      /* the remainder's step, in [0, den) */
    int32_t step;        /* floor of the step per row, pixels */
    uint32_t bias;       /* 2^32 - den, den = 16 dy > 0 */
} pdda;

_Static_assert(offsetof(pdda, p) == offsetof(pdda, u) + 4 && offsetof(pdda, step) == offsetof(pdda, estep) + 4,
               "a pdda's word pairs adjacent, for pdda_step_wide");

/* A pdda's remainder e, in [0, den), and den. */
static inline uint32_t pdda_e(const pdda *d) { return d->u - d->bias; }
static inline uint32_t pdda_den(const pdda *d) { return 0u - d->bias; }

/* Its pixel and remainder from p and e (in [0, den), den = 0 - bias set). */
static inline void pdda_set(pdda *d, int32_t p, uint32_t e)
{
    d->p = p;
    d->u = e + d->bias;
}

/* An active record: a triangle, a tiny triangle, an n-gon's header, or one edge of an n-gon. */
enum { REC_TRI = 1, REC_NGON = 2, REC_NEDGE = 3, REC_TINY = 4 };

/* A triangle is tiny when its bounding box holds at most TINY_CENTRES pixel centres inside
 * the frame and spans fewer than TINY_EXTENT pixels each way (so that its products stay far
 * inside 64 bits): most triangles of a big mesh seen small are, and such a triangle covers a
 * pixel or two. */
#define TINY_CENTRES 6
#define TINY_EXTENT 8

typedef struct rec_head {
    uint16_t next;        /* the next record in the active list (or in the n-gon's edge list) */
    uint8_t kind;
    uint8_t object;
    uint8_t clamp;        /* keep spans in range: Gouraud, a vertex is near 0 or 255; any
                             triangle, a gradient was cut to range (setup.c) */
    uint8_t plain;        /* a triangle inside the frame's columns and without the clamp: its
                             rows' spans need no cut and no clamp (span.c, tri_row) */
    int16_t y_last;       /* last row */
    uint8_t flat_px[4];   /* flat: the polygon's pixel as the row holds it (its first bpp bytes),
                             packed once at activation rather than once a span */
} rec_head;

/* A triangle. Its intensities (and depth, normals) over the screen are the plane through its
 * three vertices, which is what the textbook's interpolation down the edges and along the
 * scanline gives. The values stand at the left edge's first pixel of the current row and step
 * by constant increments, TinyGL's way: per pixel by dx; per row by dy plus dx times the left
 * edge's move, which is its floor step or one pixel more (the pdda's carry), so a row adds one
 * of two increments and multiplies nothing. v[] holds the values (depth first), then their
 * dx, then their row increments for the floor step (dy + dx step). All of it wraps modulo
 * 2^32, so the values are exactly the plane's at every pixel inside. */
typedef struct tri_rec {
    rec_head h;
    pdda left, right;
    int16_t y_switch;      /* from this row the short side is the edge v1 -> v2 (-1: none) */
    int16_t event_rows;    /* rows to go, this one counted, to the row after which it switches
                              (y_switch - 1) or ends (h.y_last), whichever comes first: one
                              decrement and test a row for both */
    uint8_t short_left;    /* the short side (v0 -> v1 -> v2) is the left edge */
    int32_t x1, y1, x2, y2;/* v1 and v2, for the switch (q28_4) */
    uint32_t v[];          /* TRI_VALS(nattr) values, depth (q16_16 of z16) first, then the
                              mode's attributes: at the first pixel; then their steps per pixel
                              (from TRI_VALS); then their row increments (from 2 TRI_VALS) */
} tri_rec;

/* A triangle's values: its depth and its attributes, one array, so that a span loop takes
 * them (and their steps after them) by one pointer. */
#define TRI_VALS(nattr) ((nattr) + 1u)

/* A tiny triangle, drawn without edges or planes: its covered pixels are found at set-up,
 * exactly by the raster's own rules (covers_xy), and each is shaded there from the plane's
 * value at its centre. Its rows then only test depth and store. That costs a pixel's
 * shading ahead of its row for a triangle's whole set-up and a span a row saved. */
typedef struct tiny_rec {
    rec_head h;
    int16_t top;                  /* the row of dy 0 */
    uint8_t n, at;                /* its covered pixels, in row order; the next one to draw */
    uint8_t dy[TINY_CENTRES];     /* each one's row, from top */
    int16_t x[TINY_CENTRES];
    uint32_t z[TINY_CENTRES];     /* q16_16 of z16, as the depth row holds it */
    uint8_t px[TINY_CENTRES][3];  /* the pixel as the row holds it (its first bpp bytes) */
} tiny_rec;

/* An n-gon (four or more vertices, or any clipped polygon): the textbook's general path. Its
 * edges step their own values down each edge, the row's crossings are sorted and paired by the
 * even-odd rule, and each span gets its per-pixel steps from one reciprocal of its width. */
typedef struct ngon_rec {
    rec_head h;
    uint16_t edges;        /* first edge record, in the order of their first rows */
    uint8_t monotone;      /* y only falls, then only rises, around it (every convex polygon):
                              each row crosses exactly two edges, the first two in the list once
                              the finished ones are dropped, so the row needs no search or sort */
} ngon_rec;

/* attr[] holds nattr values at the crossing, then their steps per row. */
typedef struct nedge_rec {
    rec_head h;            /* h.next links the n-gon's edges */
    dda x;
    int32_t x_q16, dx_q16; /* the crossing again in q16_16 pixels, for the span's ratios */
    int16_t y_first;
    uint32_t z, dz;        /* q16_16 of z16 */
    int32_t attr[];
} nedge_rec;

/* A host steps a Gouraud RGB565 triangle's three channels as one 64-bit number, b in bits
 * 0-20, g in 21-42 and r in 43-63. At every pixel drawn each channel lies inside its field
 * (q5_16, q6_16, q5_16 up to full scale plus half a step, or a triangle's rounding past either
 * end, far less than half a step), so the number's fields are the channels exactly; and as
 * the number is the channels' sum at their places, modulo 2^64, it steps by a step's sum (its
 * channels taken signed), or by a multiple of one: one add for three, wherever the values
 * lie. A triangle that needs no clamp (tri_rec) keeps its values, steps and row increments so,
 * each number in the two words after depth; span.c takes a pixel from it with one multiply. A
 * Cortex-M's 64-bit add and product cost more than its three adds. */
#if !defined(__arm__)
#define TRI_RGB64 1
static inline uint64_t rgb64_pack(uint32_t r, uint32_t g, uint32_t b)
{
    return ((uint64_t)(int64_t)(int32_t)r << 43) + ((uint64_t)(int64_t)(int32_t)g << 21) +
           (uint64_t)(int64_t)(int32_t)b;
}
static inline uint64_t rgb64_get(const uint32_t *p)
{
    uint64_t c;
    memcpy(&c, p, 8);
    return c;
}
static inline void rgb64_put(uint32_t *p, uint64_t c)
{
    memcpy(p, &c, 8);
}
#else
#define TRI_RGB64 0
#endif

typedef struct frame {
    const shade_scene *s;
    uint16_t w, h;
    shade_format format;
    unsigned bpp;
    unsigned nattr;
    int32_t chan_max[3];   /* Gouraud: full scale of each channel as the raster steps it */
    int64_t guard_kx_q16, guard_ky_q16; /* cache band half-widths per unit of -z */
    int64_t clip_kx_q16, clip_ky_q16;   /* guard band half-widths per unit of -z */
    shade_recip proj_kx, proj_ky;       /* 8 W / tan_half_x and 8 H / tan_half_y as reciprocals
                                           are kept (recip.h), for the projection (vertex.c) */
    objstate *obj;
    vcache *vc;
    uint32_t *vc_rgb;      /* Gouraud: per vertex, vc_rgb_from_q16 or VC_UNLIT_RGB */
    shade_vec3_q14 *vc_n;  /* Phong: per vertex, the eye-space unit normal or VC_UNLIT_N in x */
    void *bucket;          /* 2 h + 1 list indices, as wide as the list's (uint16, or uint32
                              with wide_links: shade__bucket), by key 2 y + direct: the polygon
                              pass's count of drawn polygons whose top row is y (direct 0), or
                              of tiny triangles drawn on row y alone (direct 1: no record,
                              shade__tiny_direct_row), then the drawn list's first entry of each
                              key (and its end) */
    int32_t *rec_delta;    /* h + 1: change in active records per row, in the rows' memory
                              (needed only before the first row is drawn) */
    uint32_t *facing;      /* a bit per polygon, each object's from a word of its own
                              (objstate.facing_word): for a mesh whose back faces the vertex
                              pass finds ahead (vertex.c, face_pass), 0 for such a back face;
                              then, for a drawn polygon, 0 when the polygon pass found it tiny
                              (tri_rows), which activation takes instead of testing it */
    uint8_t *list;         /* the drawn list, at the start of the pool (work.c) */
    uint32_t list_room;    /* the entries the polygon pass has room for */
    int wide_links;        /* the list holds uint32 polygons (65535 or more), not uint16 */
    uint8_t *work_end;
    uint32_t *zrow;        /* depth per pixel, q16_16 of z16 as stepped, 0 = nothing: kept
                              whole (not z16) so that the depth test needs no shift */
    uint8_t *row;
    int bg_byte;           /* the byte every byte of a background pixel is, or -1 */
    int32_t touch_hi;      /* the rows hold the background and depth 0 from here on: every
                              pixel a span of this row wrote lies left of it (span.c) */
    uint8_t *pool;         /* active records, rec_stride bytes each */
    size_t rec_stride;
    uint32_t rec_capacity;
    uint16_t free_rec;
    uint16_t head_rec;     /* the triangles, drawn first on each row */
    uint16_t head_tiny;    /* the tiny triangles, drawn next (span.c) */
    uint16_t head_ngon;    /* the n-gons, after them: see active.c, activate */
    uint16_t head_new;     /* the triangles joining on this row, sorted, until merged */
    uint16_t last_insert;  /* the one of them put in last, or NIL */
    uint16_t last_ngon;    /* and the convex n-gon, or NIL */
    shade_stats st;
} frame;

/* The pixel row is written a halfword (RGB565) or a word (clearing) at a time, always aligned
 * (the row is 8-byte aligned, an RGB565 pixel 2), and read by the sink as bytes. Stores go
 * through these types, which may alias anything: a plain uint16_t store into memory also
 * accessed as uint32_t would break C's aliasing rule, and memcpy of 2 bytes to a pointer of
 * unknown alignment is a library call on a Cortex-M0, which cannot store unaligned. */
#if defined(__GNUC__)
typedef uint16_t __attribute__((may_alias)) row_u16;
typedef uint32_t __attribute__((may_alias)) row_u32;
#define ROW_STORE16(p, v) (*(row_u16 *)(void *)(p) = (uint16_t)(v))
#define ROW_STORE32(p, v) (*(row_u32 *)(void *)(p) = (uint32_t)(v))
#else
#define ROW_STORE16(p, v) do { const uint16_t v16_ = (uint16_t)(v); memcpy((p), &v16_, 2); } while (0)
#define ROW_STORE32(p, v) do { const uint32_t v32_ = (uint32_t)(v); memcpy((p), &v32_, 4); } while (0)
#endif

/* Whether a triangle of this frame whose clamp flag is `clamp` keeps its channels as one
 * number (TRI_RGB64). */
static inline int tri_rgb64(const frame *f, int clamp)
{
    return TRI_RGB64 && f->s->shading == SHADE_GOURAUD && f->format == SHADE_RGB565 && !clamp;
}

static inline void *rec_at(const frame *f, uint16_t i)
{
    return f->pool + f->rec_stride * i;
}

/* Record i (at h) back to the pool's free list. */
static inline void rec_give(frame *f, rec_head *h, uint16_t i)
{
    h->next = f->free_rec;
    f->free_rec = i;
}

/* Record i (at h), whose number *link holds, out of its list and back to the pool: a finished
 * one leaves where a row's walk reaches it, with no record before it to keep. */
static inline void rec_unlink(frame *f, uint16_t *link, rec_head *h, uint16_t i)
{
    *link = h->next;
    rec_give(f, h, i);
}

/* ceil(a / 16) for any sign */
static inline int32_t ceil16(int32_t a)
{
    return -shade_asr(-a, 4);
}

/* Rows whose centre line (16 y + 8) an edge from ya down to yb crosses: top inclusive, bottom
 * exclusive (the top-left rule's vertical half). Unclamped. */
static inline int32_t first_row(int32_t ya_q4) { return ceil16(ya_q4 - 8); }
static inline int32_t last_row(int32_t yb_q4) { return ceil16(yb_q4 - 8) - 1; }

/* Vertex v as the vertex transform takes it: the q16_16 position, or for a quantised mesh
 * the q1_15 coordinates as they are (its extent is folded into the object's transform by
 * shade__object_setup_one, and a face normal's direction does not depend on it). */
static inline shade_vec3 shade__mesh_point(const shade_mesh *m, uint32_t v)
{
    if (m->positions)
        return m->positions[v];
    const shade_vec3_q15 q = m->positions_q15[v];
    const shade_vec3 p = {q.x, q.y, q.z};
    return p;
}

/* mesh.c: a polygon's normal by Newell's sum, not yet unit (each component below 2^62) */
void shade__face_normal_raw(const shade_mesh *m, uint32_t polygon, int64_t n[3]);

/* vertex.c, for flat set-up: (x, y, z) scaled to unit length in q2_14 through the reciprocal
 * root (to a unit in the last place); 0 for a zero vector */
int shade__unit_fast_q14(int64_t x, int64_t y, int64_t z, shade_vec3_q14 *out);

/* mesh.c: the unit face normal flat shading lights, as shade_face_normals stores it */
shade_vec3_q14 shade__face_normal_fast(const shade_mesh *m, uint32_t polygon);

/* The values a mode interpolates: none (flat), r g b (Gouraud), a normal and an eye position
 * (Phong). */
static inline unsigned shade__attrs_for(shade_shading m)
{
    return m == SHADE_GOURAUD ? 3u : m == SHADE_PHONG ? 6u : 0u;
}

/* One size for all three kinds of record, so that one free list serves them; inline, so that
 * the row walker, specialised per mode, steps through the pool by a constant. */
static inline size_t shade__rec_stride(shade_shading m)
{
    const size_t n = shade__attrs_for(m);
    const size_t tri = sizeof(tri_rec) + 3 * sizeof(uint32_t) * TRI_VALS(n);
    const size_t edge = sizeof(nedge_rec) + 2 * sizeof(int32_t) * n;
    size_t big = tri > edge ? tri : edge;
    big = big > sizeof(tiny_rec) ? big : sizeof(tiny_rec);
    return ((big > sizeof(ngon_rec) ? big : sizeof(ngon_rec)) + 7u) & ~(size_t)7u;
}

/* work.c */
size_t shade__fixed_bytes(const shade_work_dims *d);
size_t shade__list_bytes(const shade_work_dims *d);
size_t shade__pool_bytes(const shade_work_dims *d);
void shade__layout(frame *f, const shade_work_dims *d, void *work, size_t work_bytes); /* up to the list */
void shade__layout_pool(frame *f, const shade_work_dims *d); /* the records, after d->drawn entries */
void shade__list_sort(frame *f, uint32_t n, void *cursor);

/* Drawn-list entry i during the polygon pass: polygon g and its top row. */
static inline void shade__list_put(frame *f, uint32_t i, uint32_t g, int32_t top)
{
    if (f->wide_links) {
        uint32_t *e = (uint32_t *)(void *)f->list + 2 * (size_t)i;
        e[0] = g, e[1] = (uint32_t)top;
    } else {
        uint16_t *e = (uint16_t *)(void *)f->list + 2 * (size_t)i;
        e[0] = (uint16_t)g, e[1] = (uint16_t)top;
    }
}

/* The drawn list's first entry of key k (frame.h, bucket), or during the polygon pass its count. */
static inline uint32_t shade__bucket(const frame *f, uint32_t k)
{
    return f->wide_links ? ((const uint32_t *)f->bucket)[k] : ((const uint16_t *)f->bucket)[k];
}

static inline void shade__bucket_set(frame *f, uint32_t k, uint32_t v)
{
    if (f->wide_links)
        ((uint32_t *)f->bucket)[k] = v;
    else
        ((uint16_t *)f->bucket)[k] = (uint16_t)v;
}

/* The object that drawn polygon g (numbered across the scene's objects) belongs to. */
static inline uint8_t shade__object_of(const frame *f, uint32_t g)
{
    uint8_t oi = 0;
    while (oi + 1 < f->s->object_count && g >= f->obj[oi + 1].first_polygon)
        oi++;
    return oi;
}

/* The polygon of sorted entry i. */
static inline uint32_t shade__list_get(const frame *f, uint32_t i)
{
    return f->wide_links ? ((const uint32_t *)(const void *)f->list)[i] : ((const uint16_t *)(const void *)f->list)[i];
}

/* vertex.c */
void shade__object_setup_one(const frame *f, const shade_object *ob, objstate *o); /* first_* = 0 */
void shade__object_setup(frame *f);
void shade__vertex_pass(frame *f);
void shade__vertex_place(const frame *f, const objstate *o, shade_vec3 p, vcache *c); /* x, y, z */
void shade__vertex_shade(frame *f, const objstate *o, const shade_mesh *m, uint32_t v);
void shade__eye_point(const objstate *o, shade_vec3 p, int64_t e[3]);
void shade__project(const frame *f, const int64_t e[3], int32_t *x_q4, int32_t *y_q4, uint32_t *z);
shade_vec3_q14 shade__eye_normal(const objstate *o, shade_vec3_q14 n);

/* Attributes of mesh vertex v of object o, in the formats set-up takes; inline, as
 * activation takes it three times a triangle. fmt is f->format, a constant where activation
 * specialises it (active.c). */
static inline __attribute__((always_inline)) void shade__vertex_attrs_in(frame *f, const objstate *o, const shade_mesh *m,
                                                                           uint32_t v, int32_t *a, shade_shading mode,
                                                                           shade_format fmt)
{
    const uint32_t i = o->first_vertex + v;
    if (mode == SHADE_FLAT)
        return; /* a flat polygon's colour comes from its face (setup.c) */
    if (mode == SHADE_GOURAUD ? f->vc_rgb[i] == VC_UNLIT_RGB : f->vc_n[i].x == VC_UNLIT_N)
        shade__vertex_shade(f, o, m, v); /* its first use this frame */
    if (mode == SHADE_GOURAUD && fmt == SHADE_RGB565) {
        /* q8_3 (q8_2 for b) of 255 to q5_16 of 31 (q6_16 of 63): times 2^13 31 / 255 as
         * 254948 / 2^8, 2^13 63 / 255 as 518120 / 2^8 and 2^14 31 / 255 as 509896 / 2^8, each
         * within 2^-17 of an output step; the products stay under 2^31 */
        const uint32_t rgb = f->vc_rgb[i];
        a[0] = (int32_t)((vc_rgb_r_q3(rgb) * 254948u + 128u) >> 8);
        a[1] = (int32_t)((vc_rgb_g_q3(rgb) * 518120u + 128u) >> 8);
        a[2] = (int32_t)((vc_rgb_b_q2(rgb) * 509896u + 128u) >> 8);
    } else if (mode == SHADE_GOURAUD) {
        const uint32_t rgb = f->vc_rgb[i];
        a[0] = (int32_t)vc_rgb_r_q16(rgb), a[1] = (int32_t)vc_rgb_g_q16(rgb), a[2] = (int32_t)vc_rgb_b_q16(rgb);
    } else if (mode == SHADE_PHONG) {
        const shade_vec3_q14 n = f->vc_n[i];
        a[0] = (int32_t)n.x * 65536, a[1] = (int32_t)n.y * 65536, a[2] = (int32_t)n.z * 65536;
        /* The eye position is recomputed rather than cached: only point lights and a local
         * viewer need it, and the cache stays 12 bytes a vertex (frame.h). */
        if (o->light.has_point) {
            int64_t e[3];
            shade__eye_point(o, shade__mesh_point(m, v), e);
            for (int k = 0; k < 3; k++)
                a[3 + k] = (int32_t)e[k];
        } else {
            a[3] = a[4] = a[5] = 0;
        }
    }
}

static inline void shade__vertex_attrs(frame *f, const objstate *o, const shade_mesh *m, uint32_t v, int32_t *a)
{
    shade__vertex_attrs_in(f, o, m, v, a, f->s->shading, f->format);
}

/* clip.c */
enum { BUILD_DRAW, BUILD_CULLED, BUILD_SKIPPED, BUILD_GENERAL };

/* The common case of assembly, inline where the polygon pass and build_polygon take it: a
 * triangle whose vertices all lie in the cache band (idx: its three indices into the object's
 * cache vc). Its screen vertices (positions only) into pv and BUILD_DRAW, or BUILD_SKIPPED
 * (no area, or a front face wholly left or right of the frame), BUILD_CULLED (a back face,
 * when cull, wherever it lies), or
 * BUILD_GENERAL: a vertex lies outside, so it goes the general way (build_polygon). */
/* Its first tests, on the cache entries alone: BUILD_GENERAL, BUILD_SKIPPED for no area,
 * BUILD_CULLED, or BUILD_DRAW for a front face still to be tested against the frame. */
static inline int shade__classify_triangle(const vcache *c0, const vcache *c1, const vcache *c2, int cull)
{
    if (c0->x == VC_CLIPPED || c1->x == VC_CLIPPED || c2->x == VC_CLIPPED)
        return BUILD_GENERAL;
    /* twice the signed area (y runs down, so front faces come out negative) */
    const int64_t area2 = recip_smul(c1->x - c0->x, c2->y - c0->y) - recip_smul(c2->x - c0->x, c1->y - c0->y);
    if (area2 == 0)
        return BUILD_SKIPPED;
    if (area2 > 0 && cull) /* half of a closed mesh: tested before anything else is read */
        return BUILD_CULLED;
    return BUILD_DRAW;
}

static inline int shade__build_triangle(const frame *f, const vcache *vc, const uint16_t *idx, int cull, pvert *pv)
{
    const vcache *c0 = &vc[idx[0]], *c1 = &vc[idx[1]], *c2 = &vc[idx[2]];
    const int r = shade__classify_triangle(c0, c1, c2, cull);
    if (r != BUILD_DRAW)
        return r;
    const int32_t cx = 8 * f->w, cy = 8 * f->h;
    const int32_t minx = c0->x < c1->x ? (c0->x < c2->x ? c0->x : c2->x) : (c1->x < c2->x ? c1->x : c2->x);
    const int32_t maxx = c0->x > c1->x ? (c0->x > c2->x ? c0->x : c2->x) : (c1->x > c2->x ? c1->x : c2->x);
    if (maxx + cx <= 8 || minx + cx > 16 * f->w - 8)
        return BUILD_SKIPPED;
    pv[0].x_q4 = cx + c0->x, pv[0].y_q4 = cy + c0->y, pv[0].z = (uint32_t)c0->z << 16;
    pv[1].x_q4 = cx + c1->x, pv[1].y_q4 = cy + c1->y, pv[1].z = (uint32_t)c1->z << 16;
    pv[2].x_q4 = cx + c2->x, pv[2].y_q4 = cy + c2->y, pv[2].z = (uint32_t)c2->z << 16;
    return BUILD_DRAW;
}
/* The short way for a triangle and, when it is drawn and with_attrs, its vertices' attributes:
 * what build_polygon takes first for three indices, and activation straight away. */
static inline int shade__assemble_triangle(frame *f, const objstate *o, const shade_mesh *m, const uint16_t *idx,
                                           int cull, int with_attrs, pvert *pv)
{
    const int r = shade__build_triangle(f, f->vc + o->first_vertex, idx, cull, pv);
    if (r == BUILD_DRAW && with_attrs)
        for (unsigned k = 0; k < 3; k++)
            shade__vertex_attrs(f, o, m, idx[k], pv[k].a);
    return r;
}

/* Activation's short way for a triangle the polygon pass drew: its three cache entries into pv
 * with their attributes, and 1, or 0 when a vertex lies outside the cache band (the general
 * way then). Its area and extent were tested in the polygon pass. */
static inline __attribute__((always_inline)) int shade__load_triangle(frame *f, const objstate *o, const shade_mesh *m,
                                                                      const uint16_t *idx, pvert *pv, shade_shading mode,
                                                                      shade_format fmt)
{
    const vcache *vc = f->vc + o->first_vertex;
    const vcache *c[3] = {&vc[idx[0]], &vc[idx[1]], &vc[idx[2]]};
    if (c[0]->x == VC_CLIPPED || c[1]->x == VC_CLIPPED || c[2]->x == VC_CLIPPED)
        return 0;
    const int32_t cx = 8 * f->w, cy = 8 * f->h;
    /* unrolled: as a loop, the teapot's Gouraud frame took 0.8 % more, the an385's 0.3 % */
    _Pragma("GCC unroll 3") for (unsigned k = 0; k < 3; k++) {
        pv[k].x_q4 = cx + c[k]->x, pv[k].y_q4 = cy + c[k]->y, pv[k].z = (uint32_t)c[k]->z << 16;
        shade__vertex_attrs_in(f, o, m, idx[k], pv[k].a, mode, fmt);
    }
    return 1;
}

/* The same for any polygon p of a mesh not all of triangles: its vertices into pv (*n of
 * them) with their attributes, or 0 when one lies outside the cache band. (The triangle's
 * form above is not this with three: it keeps its entries' addresses from the test to the
 * loads, and through this loop the host's sphere took 1 % more.) */
static inline __attribute__((always_inline)) int shade__load_polygon(frame *f, const objstate *o, const shade_mesh *m,
                                                                     uint32_t p, pvert *pv, unsigned *n,
                                                                     shade_shading mode, shade_format fmt)
{
    const vcache *vc = f->vc + o->first_vertex;
    const uint32_t first = shade_mesh_poly_first(m, p), count = shade_mesh_poly_count(m, p);
    const uint16_t *idx = m->indices + first;
    for (uint32_t k = 0; k < count; k++)
        if (vc[idx[k]].x == VC_CLIPPED)
            return 0;
    const int32_t cx = 8 * f->w, cy = 8 * f->h;
    for (uint32_t k = 0; k < count; k++) {
        const vcache *c = &vc[idx[k]];
        pv[k].x_q4 = cx + c->x, pv[k].y_q4 = cy + c->y, pv[k].z = (uint32_t)c->z << 16;
        shade__vertex_attrs_in(f, o, m, idx[k], pv[k].a, mode, fmt);
    }
    *n = count;
    return 1;
}

/* Whether a triangle faces away from the eye beyond doubt, from its stored unit face normal n
 * (q2_14) and plane offset (shade_face_offsets): n . e + 2^16 offset + 2 |e|_1 bounds 2^14
 * times the eye's true distance in front of the plane from above (mesh.h), and the slack
 * (vertex.c, face_cull_setup) the eye's own error, which it also folds 2 |e|_1 into. So a face
 * found away is a back face for the screen's test too, but for a rounding of one seen all but
 * edge on, which it then drops rightly; and its vertices need not be placed at all. The eye
 * is within int32 (face_cull_setup): one 32 x 32-bit product a component on a Cortex-M. */
static inline int shade__face_away_at(int32_t ex, int32_t ey, int32_t ez, int64_t slack, shade_vec3_q14 n, int32_t offset)
{
    const int64_t d = (int64_t)n.x * ex + (int64_t)n.y * ey + (int64_t)n.z * ez + (int64_t)offset * 65536;
    return d + slack < 0;
}

static inline int shade__face_away(const objstate *o, const shade_mesh *m, uint32_t p)
{
    return shade__face_away_at(o->eye_obj[0], o->eye_obj[1], o->eye_obj[2], o->away_slack, m->face_normals[p],
                               m->face_offsets[p]);
}

/* A mesh all of triangles, its indices three a polygon. */
static inline int shade__triangle_mesh(const shade_mesh *m)
{
    return !m->poly_start && m->poly_size == 3;
}

unsigned shade__clip_polygon(const frame *f, const int64_t (*eye)[3], const int32_t (*attrs)[MAX_ATTRS],
                             unsigned n, uint8_t planes, unsigned nattr, pvert *out);
int shade__build_polygon(frame *f, uint8_t oi, uint32_t p, int with_attrs, pvert *pv, unsigned *n,
                         int *clipped);

/* render.c: the checks and the frame's constants both passes (render, measure) share */
shade_recip shade__proj_scale(uint32_t n, int32_t tan_q16);
shade_status shade__frame_start(frame *f, const shade_scene *s, const shade_target *t, shade_work_dims *d);

/* (px - xa)(yb - ya) - (xb - xa)(py - ya) for an edge a -> b going down (yb > ya): >= 0 where
 * the point lies at or right of the edge's crossing of its row. Coordinates of a drawn
 * polygon lie within 2^19 of each other, so the differences fit 32 bits. */
static inline int64_t side64_xy(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t px, int32_t py)
{
    return recip_smul(px - ax, by - ay) - recip_smul(bx - ax, py - ay);
}

/* The same in 32 bits, for a triangle within TINY_EXTENT pixels each way: its offsets are
 * below 2^8, so the products are below 2^16 (the same values exactly). */
static inline int32_t side32_xy(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t px, int32_t py)
{
    return (px - ax) * (by - ay) - (bx - ax) * (py - ay);
}

static inline int32_t side32(const pvert *a, const pvert *b, int32_t px, int32_t py)
{
    return side32_xy(a->x_q4, a->y_q4, b->x_q4, b->y_q4, px, py);
}

/* Whether triangle (x0, y0) (x1, y1) (x2, y2) (sorted by y, v0 top; short_left: v1 lies left
 * of the long edge v0 -> v2) covers the pixel centre (px, py), by the raster's own rules
 * (setup.c, span.c): a row from the top vertex inclusive to the bottom one exclusive, and in
 * the row from the left edge's crossing inclusive to the right edge's exclusive, the short
 * side being v0 -> v1 above v1 and v1 -> v2 from it on. Exact, as the raster's steps are;
 * wide: in 64 bits, else the triangle must be within TINY_EXTENT pixels each way. */
static inline int covers_xy(int wide, int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2,
                            int short_left, int32_t px, int32_t py)
{
    if (py < y0 || py >= y2)
        return 0;
    const int upper = py < y1;
    const int32_t ax = upper ? x0 : x1, ay = upper ? y0 : y1, bx = upper ? x1 : x2, by = upper ? y1 : y2;
    const int lng_in = wide ? side64_xy(x0, y0, x2, y2, px, py) >= 0 : side32_xy(x0, y0, x2, y2, px, py) >= 0;
    const int shrt_in = wide ? side64_xy(ax, ay, bx, by, px, py) >= 0 : side32_xy(ax, ay, bx, by, px, py) >= 0;
    return short_left ? shrt_in && !lng_in : lng_in && !shrt_in;
}

/* Whether a triangle whose candidate pixel centres (columns c0..c1, rows r0..r1, within the
 * frame) are at most TINY_CENTRES covers any of them: most drawn triangles of a big mesh seen
 * small are that small, and a good share of them covers none (between the pixel centres), so
 * the test saves their set-up, their vertices' lighting and their rows. wide: the triangle
 * may reach TINY_EXTENT pixels or more (its candidates cut down by the frame's edges), so the
 * edges take 64 bits. */
static inline int tri_covers_any_xy(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2, int32_t c0,
                                    int32_t c1, int32_t r0, int32_t r1, int wide)
{
    int32_t t;
    if (y1 < y0) t = x0, x0 = x1, x1 = t, t = y0, y0 = y1, y1 = t;
    if (y2 < y1) t = x1, x1 = x2, x2 = t, t = y1, y1 = y2, y2 = t;
    if (y1 < y0) t = x0, x0 = x1, x1 = t, t = y0, y0 = y1, y1 = t;
    /* the sign of twice the area, as setup.c takes it */
    const int short_left = wide ? side64_xy(x0, y0, x2, y2, x1, y1) < 0 : side32_xy(x0, y0, x2, y2, x1, y1) < 0;
    if (wide) {
        for (int32_t j = r0; j <= r1; j++)
            for (int32_t i = c0; i <= c1; i++)
                if (covers_xy(1, x0, y0, x1, y1, x2, y2, short_left, 16 * i + 8, 16 * j + 8))
                    return 1;
        return 0;
    }
    /* covers_xy's tests with the two edge values stepped along the row (by 16 dy a pixel) */
    for (int32_t j = r0; j <= r1; j++) {
        const int32_t py = 16 * j + 8, px = 16 * c0 + 8;
        if (py < y0 || py >= y2)
            continue;
        const int upper = py < y1;
        const int32_t ax = upper ? x0 : x1, ay = upper ? y0 : y1, bx = upper ? x1 : x2, by = upper ? y1 : y2;
        int32_t lng = side32_xy(x0, y0, x2, y2, px, py), shrt = side32_xy(ax, ay, bx, by, px, py);
        const int32_t dl = 16 * (y2 - y0), ds = 16 * (by - ay);
        for (int32_t i = c0; i <= c1; i++, lng += dl, shrt += ds)
            if (short_left ? shrt >= 0 && lng < 0 : lng >= 0 && shrt < 0)
                return 1;
    }
    return 0;
}

static inline int tri_covers_any_in(const pvert *pv, int32_t c0, int32_t c1, int32_t r0, int32_t r1, int wide)
{
    return tri_covers_any_xy(pv[0].x_q4, pv[0].y_q4, pv[1].x_q4, pv[1].y_q4, pv[2].x_q4, pv[2].y_q4, c0, c1, r0, r1, wide);
}

static inline int tri_covers_any(const pvert *pv, int32_t c0, int32_t c1, int32_t r0, int32_t r1)
{
    int32_t minx = pv[0].x_q4, maxx = minx, miny = pv[0].y_q4, maxy = miny;
    for (unsigned k = 1; k < 3; k++) {
        minx = pv[k].x_q4 < minx ? pv[k].x_q4 : minx, maxx = pv[k].x_q4 > maxx ? pv[k].x_q4 : maxx;
        miny = pv[k].y_q4 < miny ? pv[k].y_q4 : miny, maxy = pv[k].y_q4 > maxy ? pv[k].y_q4 : maxy;
    }
    return tri_covers_any_in(pv, c0, c1, r0, r1, maxx - minx >= 16 * TINY_EXTENT || maxy - miny >= 16 * TINY_EXTENT);
}

/* A triangle's candidate pixel centres within the frame (screen vertices in q28_4): columns
 * c0..c1, then rows r0..r1, and its extents. The x extent comes first: 0 when no column's
 * centre lies inside it (common for the tiny triangles of a big mesh seen small), and then
 * the rest is not found. */
typedef struct tri_box {
    int32_t c0, c1, r0, r1;
    int32_t wx, wy; /* max - min, q28_4 */
} tri_box;

/* Within TINY_EXTENT pixels each way, so that its edge functions fit 32 bits. */
static inline int tri_box_small(const tri_box *b)
{
    return b->wx < 16 * TINY_EXTENT && b->wy < 16 * TINY_EXTENT;
}

/* A triangle's candidate columns c0..c1 within the frame (screen x in q28_4), and its x extent. */
static inline int32_t tri_cols(const frame *f, int32_t x0, int32_t x1, int32_t x2, int32_t *c0, int32_t *c1)
{
    const int32_t minx = x0 < x1 ? (x0 < x2 ? x0 : x2) : (x1 < x2 ? x1 : x2);
    const int32_t maxx = x0 > x1 ? (x0 > x2 ? x0 : x2) : (x1 > x2 ? x1 : x2);
    const int32_t a = ceil16(minx - 8), c = ceil16(maxx - 8) - 1;
    *c0 = a < 0 ? 0 : a, *c1 = c > f->w - 1 ? f->w - 1 : c;
    return maxx - minx;
}

static inline int tri_box_of(const frame *f, int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2,
                             tri_box *b)
{
    const int32_t wx = tri_cols(f, x0, x1, x2, &b->c0, &b->c1);
    if (b->c0 > b->c1)
        return 0;
    const int32_t miny = y0 < y1 ? (y0 < y2 ? y0 : y2) : (y1 < y2 ? y1 : y2);
    const int32_t maxy = y0 > y1 ? (y0 > y2 ? y0 : y2) : (y1 > y2 ? y1 : y2);
    const int32_t r = first_row(miny), d = last_row(maxy);
    b->r0 = r < 0 ? 0 : r, b->r1 = d > f->h - 1 ? f->h - 1 : d;
    b->wx = wx, b->wy = maxy - miny;
    return 1;
}

/* The rows a drawn triangle covers, and whether it draws anything (its one record): 0, 1, 2
 * for one that is tiny (shade__tiny_centres would find it so), or 3 for a tiny one whose
 * candidate pixel centres all lie on one row, *row_out (it takes no record). What shade__poly_rows
 * gives for a triangle, on scalars, so that the polygon pass can take it
 * straight from the vertex cache. Forced inline: GCC left it out of line in the polygon pass,
 * a call a front face; inline, the teapot's frame took 0.7 % fewer instructions. */
static inline __attribute__((always_inline)) int32_t tri_rows(const frame *f, int32_t x0, int32_t y0, int32_t x1,
                                                              int32_t y1, int32_t x2, int32_t y2, int32_t *top_out,
                                                              int32_t *bottom_out, int32_t *row_out)
{
    tri_box b;
    if (!tri_box_of(f, x0, y0, x1, y1, x2, y2, &b))
        return 0;
    *top_out = b.r0, *bottom_out = b.r1;
    if (b.r0 > b.r1)
        return 0;
    if ((b.c1 - b.c0 + 1) * (b.r1 - b.r0 + 1) > TINY_CENTRES)
        return 1;
    if (!tri_box_small(&b)) /* the frame cut its candidates down */
        return tri_covers_any_xy(x0, y0, x1, y1, x2, y2, b.c0, b.c1, b.r0, b.r1, 1);
    if (b.r0 != b.r1) /* tiny over rows (tiny_rec) */
        return 2 * tri_covers_any_xy(x0, y0, x1, y1, x2, y2, b.c0, b.c1, b.r0, b.r1, 0);
    *row_out = b.r0;
    /* tiny with one row of candidates: drawn on it straight from the cache (span.c,
     * shade__tiny_direct_row) */
    return 3 * tri_covers_any_xy(x0, y0, x1, y1, x2, y2, b.c0, b.c1, b.r0, b.r1, 0);
}

/* A triangle's vertices by y: v[0] the top, v[2] the bottom (ties keep their order). */
static inline void tri_sort_y(const pvert *pv, const pvert **v0, const pvert **v1, const pvert **v2)
{
    const pvert *a = &pv[0], *b = &pv[1], *c = &pv[2], *tmp;
    if (b->y_q4 < a->y_q4) tmp = a, a = b, b = tmp;
    if (c->y_q4 < b->y_q4) tmp = b, b = c, c = tmp;
    if (b->y_q4 < a->y_q4) tmp = a, a = b, b = tmp;
    *v0 = a, *v1 = b, *v2 = c;
}

/* The rows a built polygon covers and the records it takes there (0: it draws nothing), for
 * the polygon pass and shade_measure alike; inline, as it runs once a polygon a frame. -1,
 * when direct (a triangle mesh's triangle straight from the cache, as the polygon pass takes
 * it), for a tiny triangle drawn on its one row without a record (tri_rows' 3): the row in
 * *top_out. */
static inline int32_t shade__poly_rows(const frame *f, const pvert *pv, unsigned n, int built, int direct,
                                       int32_t *top_out, int32_t *bottom_out)
{
    if (built == BUILD_DRAW && n == 3) { /* a triangle's edges cover every row of its extent */
        int32_t row = 0;
        const int32_t r = tri_rows(f, pv[0].x_q4, pv[0].y_q4, pv[1].x_q4, pv[1].y_q4, pv[2].x_q4, pv[2].y_q4, top_out,
                                   bottom_out, &row);
        if (r == 3 && direct) {
            *top_out = *bottom_out = row;
            return -1;
        }
        return r != 0;
    }
    int32_t top = INT32_MAX, bottom = -1, edges = 0;
    /* no pixel centre (16 i + 8) inside its x extent: nothing to draw */
    int has_centre = 0;
    int32_t c0 = 0, c1 = -1;
    if (built == BUILD_DRAW) { /* screen x of a drawn polygon is far inside int32 */
        int32_t minx = pv[0].x_q4, maxx = pv[0].x_q4;
        for (unsigned k = 1; k < n; k++) {
            minx = pv[k].x_q4 < minx ? pv[k].x_q4 : minx;
            maxx = pv[k].x_q4 > maxx ? pv[k].x_q4 : maxx;
        }
        c0 = ceil16(minx - 8), c1 = ceil16(maxx - 8) - 1;
        has_centre = c0 <= c1 && c1 >= 0 && c0 < f->w;
    }
    for (unsigned k = 0; has_centre && k < n; k++) {
        const pvert *a = &pv[k], *b = &pv[k + 1 < n ? k + 1 : 0];
        if (a->y_q4 == b->y_q4)
            continue;
        int32_t r0 = first_row(a->y_q4 < b->y_q4 ? a->y_q4 : b->y_q4);
        int32_t r1 = last_row(a->y_q4 < b->y_q4 ? b->y_q4 : a->y_q4);
        r0 = r0 < 0 ? 0 : r0;
        r1 = r1 > f->h - 1 ? f->h - 1 : r1;
        if (r0 > r1)
            continue;
        top = r0 < top ? r0 : top;
        bottom = r1 > bottom ? r1 : bottom;
        edges++;
    }
    *top_out = top, *bottom_out = bottom;
    if (edges == 0)
        return 0;
    return n == 3 ? 1 : 1 + edges; /* a triangle is one record; an n-gon a header and one per edge */
}

/* Whether assembled triangle pv is tiny (tiny_rec), and if so its candidate centres: columns
 * c0..c1 and rows r0..r1, within the frame. Inline, as activation takes it for every triangle
 * the polygon pass found tiny. */
static inline int shade__tiny_centres(const frame *f, const pvert *pv, tri_box *b)
{
    tri_box t;
    if (!tri_box_of(f, pv[0].x_q4, pv[0].y_q4, pv[1].x_q4, pv[1].y_q4, pv[2].x_q4, pv[2].y_q4, &t) || !tri_box_small(&t) ||
        t.r0 > t.r1 || (t.c1 - t.c0 + 1) * (t.r1 - t.r0 + 1) > TINY_CENTRES)
        return 0;
    *b = t;
    return 1;
}

/* A Gouraud tiny pixel's channels from their values at the centre (q8_16): each clamped to
 * its range (a centre's value lies between the vertices' but for the rounding), half a step
 * added; and an RGB565 one's word from them (in the fields' units), the integer parts side by
 * side. shade__tiny_shade's, and setup.c's inline for the common tiny pixel. */
static inline __attribute__((always_inline)) void shade__tiny_channels(const frame *f, const int32_t *a, uint32_t c[3])
{
    _Pragma("GCC unroll 3") for (unsigned k = 0; k < 3; k++)
        c[k] = (uint32_t)(a[k] < 0 ? 0 : a[k] > f->chan_max[k] ? f->chan_max[k] : a[k]) + HALF_STEP;
}

static inline __attribute__((always_inline)) uint32_t shade__tiny_word565(const frame *f, const int32_t *a)
{
    uint32_t c[3];
    shade__tiny_channels(f, a, c);
    return (c[0] >> 16) << 11 | (c[1] >> 16) << 5 | c[2] >> 16;
}

/* One tiny-triangle pixel into the rows at column x, depth-tested (its depth z, its pixel px as
 * setup.c's tiny_pixels gives them); 1 when it covered a pixel nothing had. For a tiny record's
 * row (span.c, tiny_row) and a one-row tiny triangle (setup.c) alike. */
static inline __attribute__((always_inline)) uint32_t shade__tiny_put(uint8_t *row, uint32_t *zrow, unsigned bpp,
                                                                    int32_t x, uint32_t z, const uint8_t px[3])
{
    const uint32_t old = zrow[x];
    if (z <= old)
        return 0;
    zrow[x] = z;
    if (bpp == 2) { /* RGB565: one halfword store (the row is 2-aligned) */
        uint16_t v;
        memcpy(&v, px, 2);
        ROW_STORE16(row + (size_t)x * 2, v);
    } else {
        for (unsigned c = 0; c < bpp; c++)
            row[(size_t)x * bpp + c] = px[c];
    }
    return old == 0;
}

/* setup.c */
uint32_t shade__flat_colour(const frame *f, uint8_t oi, uint32_t p);
void shade__dda_init(dda *d, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int32_t row);
void shade__pdda_init(pdda *d, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int32_t row);
void shade__tri_setup(const frame *f, tri_rec *t, const pvert *pv, int32_t row);
void shade__tri_switch(const frame *f, tri_rec *t, int32_t row);
void shade__tiny_setup(const frame *f, tiny_rec *t, const pvert *pv, const tri_box *b);
void shade__tiny_direct_row(frame *f, int32_t row, uint32_t first, uint32_t end); /* its one-row tiny triangles */
/* what it draws of one (h: its object and flat pixel) on a row among columns c0..c1: column,
 * depth and pixel each, at most TINY_CENTRES; how many (for the tests) */
unsigned shade__tiny_direct(const frame *f, const rec_head *h, const pvert *pv, int32_t c0, int32_t c1, int32_t row,
                            int16_t *x, uint32_t *z, uint8_t (*px)[3]);
uint16_t shade__ngon_setup(frame *f, ngon_rec *g, const pvert *pv, unsigned n, int32_t row);

/* active.c */
void shade__pool_init(frame *f, uint32_t count);
void shade__activate_row(frame *f, int32_t row, uint32_t first, uint32_t end); /* entries first..end - 1 */
void shade__queue_tri(frame *f, uint16_t i);
void shade__merge_row(frame *f);
void shade__retire_ngon(frame *f, uint16_t *link, uint16_t i);

/* span.c */
void shade__draw_row(frame *f, int32_t row);
void shade__tiny_shade(const frame *f, const rec_head *h, const int32_t *a, uint8_t out[3]);

/* One step of a DDA down a row. */
static inline void dda_step(dda *d)
{
    d->xq += d->step;
    d->rem += d->rstep;
    if (d->rem >= d->dy) {
        d->rem -= d->dy;
        d->xq++;
    }
}

/* A pdda's first pixel for a row whose centre lies off (in [0, 16)) below the edge's top
 * (xa - 8 = 16 qa + ra), from its step (d->step, d->estep, d->bias set) instead of a second
 * division. estep = 16 dx - den step is 16 r with r = dx - dy step in [0, dy); with
 * step off = 16 a + b (b in [0, 16)), N = ra dy + dx off + den - 1 = a den + R for
 * R = (b + ra + 16) dy + r off - 1, which lies in [0, 4 den): a few subtractions find the
 * rest. For a Cortex-M0, whose every division is a library call of 60 instructions or more;
 * tests/test_stages.c holds it to the division. */
static inline void pdda_first_by_step(pdda *d, int32_t qa, int32_t ra, int32_t dy, int32_t off)
{
    const int32_t so = d->step * off;
    int32_t p = qa + shade_asr(so, 4);
    const uint32_t den = pdda_den(d);
    uint32_t e = (uint32_t)(((so & 15) + ra + 16) * dy + (int32_t)(d->estep >> 4) * off - 1);
    while (e >= den)
        e -= den, p++;
    pdda_set(d, p, e);
}

/* One step down a row; 1 when the remainder carried (the pixel moved one more than the floor
 * step), for a left edge's values to move with it. u + estep lies in [2^32 - den, 2^32 + den):
 * past 2^32 the pixel takes the carry, and the low word, now e + estep - den in [0, den) (so
 * below estep, which it is not otherwise: 2^32 - den > estep), takes the bias back without
 * another. In words, for a Cortex-M (an M0's 64-bit add and compare cost more than this), and
 * on a little-endian host with each pair of words as one number: one add steps both. */
static inline int pdda_step_words(pdda *d)
{
    d->p += d->step;
    const uint32_t u = d->u + d->estep;
    if (u < d->estep) {
        d->u = u + d->bias;
        d->p++;
        return 1;
    }
    d->u = u;
    return 0;
}

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
static inline int pdda_step_wide(pdda *d)
{
    uint64_t x, s;
    memcpy(&x, &d->u, 8); /* u, then p */
    memcpy(&s, &d->estep, 8);
    x += s;
    const int carry = (uint32_t)x < d->estep;
    if (carry)
        x += d->bias;
    memcpy(&d->u, &x, 8);
    return carry;
}
#endif

static inline int pdda_step(pdda *d)
{
#if !defined(__arm__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    return pdda_step_wide(d);
#else
    return pdda_step_words(d);
#endif
}

/* The first pixel whose centre is at or right of the crossing: ceil((x - 8) / 16). A left
 * edge starts its span there and a right edge ends it there (exclusive), the top-left rule's
 * horizontal half. */
static inline int32_t dda_pixel(const dda *d)
{
    return shade_asr(d->xq + 7 + (d->rem != 0), 4);
}

#endif
