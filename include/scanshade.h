/* scanshade.h - a fixed-point polygon shader for small displays: flat, Gouraud and Phong
 * shading, one scanline at a time, integers only, no allocation. This header includes the
 * whole public API; each module also has its own header under scanshade/.
 *
 * ==== A frame, start to finish (the test suite compiles and runs this very example) ========
 *
 * EXAMPLE BEGIN
 *   #include <stdio.h>
 *   #include "scanshade.h"
 *
 *   extern const shade_mesh model;               // from: scanshade mesh2c model.obj --name model
 *   static uint8_t work[64 * 1024] __attribute__((aligned(8)));  // the caller owns all memory
 *
 *   static int row(void *user, uint16_t y, const uint8_t *px, uint16_t w)
 *   {
 *       (void)w;
 *       *(uint32_t *)user += px[0] + y;          // a display would take the row here
 *       return 0;
 *   }
 *
 *   int main(void)
 *   {
 *       const shade_light light = {.kind = SHADE_LIGHT_DIRECTIONAL,
 *                                  .vec = {SHADE_ONE_Q16 / 2, SHADE_ONE_Q16, SHADE_ONE_Q16},
 *                                  .colour = {SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16}};
 *       const shade_object obj = {.mesh = &model, .model = shade_transform_identity(),
 *                                 .material = {.colour = {SHADE_ONE_Q16, SHADE_ONE_Q16 * 3 / 4, SHADE_ONE_Q16 / 2},
 *                                              .ambient = SHADE_ONE_Q16 / 10, .diffuse = SHADE_ONE_Q16 * 9 / 10,
 *                                              .specular = SHADE_ONE_Q16 / 2, .shininess = 32}};
 *       shade_scene scene = {.objects = &obj, .object_count = 1, .lights = &light, .light_count = 1,
 *                            .ambient = {SHADE_ONE_Q16, SHADE_ONE_Q16, SHADE_ONE_Q16},
 *                            .camera = {.tan_half_x = SHADE_ONE_Q16 / 2, .tan_half_y = SHADE_ONE_Q16 * 3 / 8,
 *                                       .near = SHADE_ONE_Q16 / 10},
 *                            .shading = SHADE_PHONG};
 *       const shade_vec3 eye = {0, SHADE_ONE_Q16, 4 * SHADE_ONE_Q16}, at = {0, 0, 0}, up = {0, SHADE_ONE_Q16, 0};
 *       if (shade_look_at(&scene.camera.view, eye, at, up) != 0)
 *           return 1;
 *       uint32_t sum = 0;
 *       const shade_sink sink = {.user = &sum, .write_row = row};
 *       const shade_target target = {.width = 320, .height = 240, .format = SHADE_RGB565, .sink = &sink};
 *       shade_stats st;
 *       const shade_status s = shade_render(&scene, &target, work, sizeof work, &st);
 *       printf("%s: %u pixels covered\n", shade_status_text(s), st.pixels_covered);
 *       return s == SHADE_OK ? 0 : 1;
 *   }
 * EXAMPLE END
 *
 * SHADE_ERR_EDGES says the work area holds too few active records for the busiest row:
 * stats.edges_needed says how many. shade_measure() gives the exact size a frame needs
 * without a work area (a host can malloc that); on a device, `scanshade scene2c` prints it
 * for the scenes the firmware draws, or shade_scene_dims() and shade_work_size() give the
 * worst case.
 *
 * ==== Conventions ============================================================================
 *   - Fixed point everywhere, the format in the type or the name: qA_B has A integer bits (sign
 *     included) and B fraction bits. shade_q16 (q16_16) for coordinates, matrices, colours and
 *     coefficients (SHADE_ONE_Q16 is 1.0); q2_14 for mesh normals; see scanshade/fixed.h.
 *   - Rounding to nearest, halves away from zero; >> of a negative number is arithmetic (the
 *     build asserts it).
 *   - The caller owns all memory; nothing allocates, nothing reads a clock or a file.
 *   - Rows reach the sink top to bottom, once each; a sink callback returning non-zero stops
 *     the frame (SHADE_ERR_SINK).
 *   - The eye looks down -z with +y up; screen x runs right, y down; pixel centres at +1/2; the
 *     top-left rule decides shared edges; polygons are front-facing counter-clockwise.
 *
 * ==== Index ==================================================================================
 *   render.h  shade_render, shade_measure, shade_work_size, shade_scene_dims, shade_status_text,
 *             shade_turn_objects
 *   sink.h    shade_format_bytes, shade_format_row_bytes, shade_pack_pixel
 *   panel.h   SPI display controllers: shade_panel_init, shade_panel_madctl and the drivers
 *             shade_panel_st7735_128x160, _st7735_80x160, _ili9341, _st7789_240x240,
 *             _st7789_240x320, _ssd0323, _ssd1306
 *   dither.h  rows to GRAY4, MONO1 or RGB565, dithered or not: shade_dither_init (a sink
 *             between the renderer and a panel), shade_dither_row, shade_dither_err_count
 *   mesh.h    shade_mesh_check, shade_face_normal, shade_face_normals, shade_face_offsets,
 *             shade_vertex_normals, shade_mesh_poly_first, shade_mesh_poly_count
 *   geom.h    shade_look_at, shade_mat3_identity, shade_mat3_mul, shade_mat3_apply,
 *             shade_mat3_rotate, shade_transform_identity, shade_transform_compose,
 *             shade_transform_point
 *   light.h   the light and material types (the model itself is the renderer's own)
 *   fixed.h   shade_asr, shade_asr64, shade_round_shift, shade_div_round, shade_sat32,
 *             shade_mul_q16, shade_div_q16, shade_isqrt64, shade_rsqrt_q28, shade_sin_q16,
 *             shade_cos_q16, shade_dot_q32, shade_cross_q16, shade_normalize_q16, shade_unit_q14
 *   wire.h    the serial protocol: shade_wire_tx_size, shade_wire_tx_init, shade_wire_tx_hello,
 *             shade_wire_tx_log, shade_wire_sink, shade_wire_rx_size, shade_wire_rx_init,
 *             shade_wire_rx_feed, shade_wire_rx_missing, shade_wire_rx_hello,
 *             shade_wire_error_name, shade_wire_format_code, shade_wire_format_of,
 *             shade_wire_row_units, shade_wire_unit_bytes,
 *             shade_wire_delta_encode, shade_wire_delta_decode, shade_crc16, shade_crc32,
 *             shade_cobs_encode, shade_cobs_decode
 */
#ifndef SCANSHADE_H
#define SCANSHADE_H

#define SHADE_VERSION_MAJOR 0
#define SHADE_VERSION_MINOR 5
#define SHADE_VERSION_PATCH 0

#include "scanshade/dither.h"
#include "scanshade/fixed.h"
#include "scanshade/geom.h"
#include "scanshade/light.h"
#include "scanshade/mesh.h"
#include "scanshade/panel.h"
#include "scanshade/render.h"
#include "scanshade/sink.h"
#include "scanshade/wire.h"

#endif
