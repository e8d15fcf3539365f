/* fuzz_mesh.c - libFuzzer: the input as a mesh file, read from memory by each reader (OBJ,
 * STL, PLY) with and without welding and a crease angle. Checked: a read that fails says
 * "name:..." (the file and where); one that succeeds gives a mesh shade_mesh_check takes,
 * and that mesh renders in every mode into exactly the work area shade_measure asks for,
 * each row once and in order. Seeds: any mesh files (make fuzz uses tests/data). */
#define _GNU_SOURCE /* fmemopen */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "obj.h"
#include "ply.h"
#include "scene.h"
#include "stl.h"

#define FW 40
#define FH 30

static int begin(void *u, uint16_t w, uint16_t h, shade_format f)
{
    (void)f;
    if (w != FW || h != FH)
        abort();
    *(int *)u = 0;
    return 0;
}

static int row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    int *next = u;
    if (y != *next || !px || w != FW)
        abort();
    ++*next;
    return 0;
}

static int end(void *u)
{
    if (*(int *)u != FH)
        abort();
    return 0;
}

static void render_all_modes(const shade_mesh *m)
{
    for (int mode = 0; mode < 3; mode++) {
        host_scene hs;
        if (!scene_reference_sphere(&hs, (shade_shading)mode, 4, 8))
            abort();
        hs.objects[0].mesh = m; /* in the sphere's place: fitted to [-1, 1], 3 units ahead */
        int next = 0;
        const shade_sink sk = {&next, begin, row, end};
        const shade_target t = {FW, FH, SHADE_RGB565, &sk};
        size_t bytes = 0;
        const shade_status ms = shade_measure(&hs.scene, &t, &bytes);
        if (ms == SHADE_OK) {
            void *work = malloc(bytes);
            const shade_status r = shade_render(&hs.scene, &t, work, bytes, NULL);
            free(work);
            if (r != SHADE_OK) {
                fprintf(stderr, "render %d in the measured %zu bytes\n", r, bytes);
                abort();
            }
        } else if (ms != SHADE_ERR_EDGES) { /* more records a row than any work area holds */
            fprintf(stderr, "measure %d\n", ms);
            abort();
        }
        scene_free(&hs);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const uint8_t nothing = 0;
    for (int kind = 0; kind < 3; kind++)
        for (int variant = 0; variant < 2; variant++) {
            /* fmemopen takes no empty buffer: an empty file is one byte, read past */
            FILE *f = fmemopen((void *)(size ? data : &nothing), size ? size : 1, "rb");
            if (!f)
                return 0;
            if (!size)
                (void)fgetc(f);
            const mesh_options opt = {0, variant, variant ? 30.0 : 0.0};
            host_mesh m;
            char err[256] = "";
            const int rc = kind == 0   ? obj_read(f, "fz", &opt, &m, NULL, err, sizeof err)
                           : kind == 1 ? stl_read(f, "fz", &opt, &m, NULL, err, sizeof err)
                                       : ply_read(f, "fz", &opt, &m, NULL, err, sizeof err);
            fclose(f);
            if (rc != 0) {
                if (strncmp(err, "fz", 2) != 0) {
                    fprintf(stderr, "an error that does not name the file: '%s'\n", err);
                    abort();
                }
                continue;
            }
            if (shade_mesh_check(&m.mesh) != 0) {
                fprintf(stderr, "reader %d gave a mesh shade_mesh_check refuses\n", kind);
                abort();
            }
            if (variant == 0)
                render_all_modes(&m.mesh);
            shapes_free(&m);
        }
    return 0;
}
