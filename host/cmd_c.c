/* cmd_c.c - scanshade mesh2c and scene2c: meshes and scenes as const C data for firmware. */
#include "commands.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <stb/stb_image_write.h>

#include "args.h"
#include "font.h"
#include "image.h"
#include "link.h"
#include "outfile.h"
#include "meshload.h"
#include "ref.h"
#include "scanshade/wire.h"
#include "scene.h"
#include "model_opts.h"

/* The size every polygon has, or 0 when they differ: then no poly_start table is needed. */
static uint32_t uniform_poly_size(const shade_mesh *me)
{
    const uint32_t n = me->polygon_count ? shade_mesh_poly_count(me, 0) : 0;
    for (uint32_t p = 1; p < me->polygon_count; p++)
        if (shade_mesh_poly_count(me, p) != n)
            return 0;
    return n;
}

/* A quantised mesh's extent: the largest coordinate, a little more, so that it maps to at
 * most 32767 in q1_15. */
static shade_q16 quantised_extent(const shade_mesh *me)
{
    int64_t big = 1;
    for (uint32_t i = 0; i < me->vertex_count; i++) {
        const int64_t c[3] = {me->positions[i].x, me->positions[i].y, me->positions[i].z};
        for (int a = 0; a < 3; a++)
            big = c[a] > big ? c[a] : -c[a] > big ? -c[a] : big;
    }
    return (shade_q16)((big * 32768 + 32766) / 32767);
}

static int16_t to_q15(int32_t v, shade_q16 extent)
{
    const int64_t q = ((int64_t)v * 32768 * 2 + (v < 0 ? -extent : extent)) / (2 * (int64_t)extent); /* rounded */
    return (int16_t)(q > 32767 ? 32767 : q < -32767 ? -32767 : q);
}

static void emit_mesh(FILE *f, const char *name, const shade_mesh *me, int is_static, int quantise)
{
    const uint32_t nidx = shade_mesh_poly_first(me, me->polygon_count);
    const uint32_t uniform = uniform_poly_size(me); /* all triangles, say: no poly_start */
    const shade_q16 extent = quantise ? quantised_extent(me) : 0;
    /* the positions as written, and the face normals the renderer would find from them
     * (quantised ones give slightly different directions), so the frames are the same */
    shade_vec3_q14 *fnrm = calloc(me->polygon_count ? me->polygon_count : 1, sizeof *fnrm);
    int32_t *foff = calloc(me->polygon_count ? me->polygon_count : 1, sizeof *foff);
    shade_vec3_q15 *q15 = quantise ? calloc(me->vertex_count, sizeof *q15) : NULL;
    if (!fnrm || !foff || (quantise && !q15)) {
        fprintf(stderr, "mesh2c: out of memory\n");
        exit(1);
    }
    shade_mesh qm = *me;
    if (quantise) {
        for (uint32_t i = 0; i < me->vertex_count; i++)
            q15[i] = (shade_vec3_q15){to_q15(me->positions[i].x, extent), to_q15(me->positions[i].y, extent),
                                      to_q15(me->positions[i].z, extent)};
        qm.positions = NULL, qm.positions_q15 = q15, qm.extent_q16 = extent;
    }
    shade_face_normals(&qm, fnrm);
    shade_face_offsets(&qm, fnrm, foff);
    if (quantise) {
        fprintf(f, "/* q1_15 fractions of the extent, %d / 65536 */\n", extent);
        fprintf(f, "static const shade_vec3_q15 %s_positions_q15[%u] = {\n", name, me->vertex_count);
        for (uint32_t i = 0; i < me->vertex_count; i++)
            fprintf(f, "    {%d, %d, %d},\n", q15[i].x, q15[i].y, q15[i].z);
    } else {
        fprintf(f, "static const shade_vec3 %s_positions[%u] = {\n", name, me->vertex_count);
        for (uint32_t i = 0; i < me->vertex_count; i++)
            fprintf(f, "    {%d, %d, %d},\n", me->positions[i].x, me->positions[i].y, me->positions[i].z);
    }
    fprintf(f, "};\n\nstatic const shade_vec3_q14 %s_normals[%u] = {\n", name, me->vertex_count);
    for (uint32_t i = 0; i < me->vertex_count; i++)
        fprintf(f, "    {%d, %d, %d},\n", me->normals[i].x, me->normals[i].y, me->normals[i].z);
    fprintf(f, "};\n\nstatic const shade_vec3_q14 %s_face_normals[%u] = {\n", name, me->polygon_count ? me->polygon_count : 1);
    for (uint32_t p = 0; p < me->polygon_count; p++)
        fprintf(f, "    {%d, %d, %d},\n", fnrm[p].x, fnrm[p].y, fnrm[p].z);
    fprintf(f, "};\n\nstatic const int32_t %s_face_offsets[%u] = {\n", name, me->polygon_count ? me->polygon_count : 1);
    for (uint32_t p = 0; p < me->polygon_count; p++)
        fprintf(f, "%s%d,%s", p % 8 == 0 ? "    " : " ", foff[p], p % 8 == 7 || p + 1 == me->polygon_count ? "\n" : "");
    free(fnrm);
    free(foff);
    free(q15);
    fprintf(f, "};\n\nstatic const uint16_t %s_indices[%u] = {\n", name, nidx);
    for (uint32_t i = 0; i < nidx; i++)
        fprintf(f, "%s%u,%s", i % 12 == 0 ? "    " : " ", me->indices[i], i % 12 == 11 || i + 1 == nidx ? "\n" : "");
    fprintf(f, "};\n\n");
    if (!uniform) {
        fprintf(f, "static const uint32_t %s_poly_start[%u] = {\n", name, me->polygon_count + 1);
        for (uint32_t i = 0; i <= me->polygon_count; i++)
            fprintf(f, "%s%u,%s", i % 12 == 0 ? "    " : " ", me->poly_start[i], i % 12 == 11 || i == me->polygon_count ? "\n" : "");
        fprintf(f, "};\n\n");
    }
    fprintf(f, "%sconst shade_mesh %s = {\n", is_static ? "static " : "", name);
    if (quantise)
        fprintf(f, "    .positions_q15 = %s_positions_q15,\n    .extent_q16 = %d,\n", name, extent);
    else
        fprintf(f, "    .positions = %s_positions,\n", name);
    fprintf(f, "    .normals = %s_normals,\n    .face_normals = %s_face_normals,\n    .face_offsets = %s_face_offsets,\n"
               "    .indices = %s_indices,\n", name, name, name, name);
    if (!uniform)
        fprintf(f, "    .poly_start = %s_poly_start,\n", name);
    else
        fprintf(f, "    .poly_size = %u,\n", uniform);
    fprintf(f, "    .vertex_count = %u,\n    .polygon_count = %u,\n};\n\n", me->vertex_count, me->polygon_count);
}

/* The flash a mesh takes as mesh2c writes it. */
static size_t mesh_flash(const shade_mesh *me, int quantise)
{
    return me->vertex_count * ((quantise ? sizeof(shade_vec3_q15) : sizeof(shade_vec3)) + sizeof(shade_vec3_q14)) +
           me->polygon_count * (sizeof(shade_vec3_q14) + sizeof(int32_t)) + /* face normals and offsets */
           shade_mesh_poly_first(me, me->polygon_count) * 2u + (uniform_poly_size(me) ? 0 : (me->polygon_count + 1u) * 4u);
}

static void emit_transform(FILE *f, const shade_transform *t)
{
    fprintf(f, "{{{{%d, %d, %d}, {%d, %d, %d}, {%d, %d, %d}}}, %d, {%d, %d, %d}}", t->rot.m[0][0], t->rot.m[0][1],
            t->rot.m[0][2], t->rot.m[1][0], t->rot.m[1][1], t->rot.m[1][2], t->rot.m[2][0], t->rot.m[2][1],
            t->rot.m[2][2], t->scale, t->move.x, t->move.y, t->move.z);
}

static const char scene2c_help[] =
    "usage: scanshade scene2c demo|small|sphere [--size WxH] [-o SCENE.c] [--name NAME] [--spin N]\n"
    "  writes a built-in scene (meshes, objects, lights, camera) as const C data for firmware:\n"
    "  demo is the sphere, torus and cube of make demo; small is a lighter sphere and cube for\n"
    "  boards with little RAM; sphere is the benchmark's reference sphere (make bench). The\n"
    "  firmware sets .shading itself. --spin N sizes the work area for the objects turned by\n"
    "  every k/N of a turn about their vertical axes (k = 0..N-1), as a spinning firmware draws.\n";

int cmd_scene2c(int argc, char **argv)
{
    static const struct option opts[] = {
        {"size", 1, 0, 's'}, {"output", 1, 0, 'o'}, {"name", 1, 0, 'n'}, {"spin", 1, 0, 'S'},
        {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
    unsigned w = 320, h = 240;
    int spin = 1;
    const char *out = NULL, *name = "scene";
    optind = 1;
    for (int c; (c = getopt_long(argc, argv, "o:", opts, NULL)) != -1;) {
        if (c == 's') {
            if (!args_size("scanshade scene2c", "--size", optarg, SHADE_MAX_SIZE, &w, &h))
                return 2;
            continue;
        }
        if (c == 'o') { out = optarg; continue; }
        if (c == 'n') { name = optarg; continue; }
        if (c == 'S') {
            if (!args_int("scanshade scene2c", "--spin", optarg, 1, 65536, &spin))
                return 2;
            continue;
        }
        if (c == 'h') { fputs(scene2c_help, stdout); return 0; }
        fputs(scene2c_help, stderr);
        return 2;
    }
    if (optind != argc - 1 ||
        (strcmp(argv[optind], "demo") && strcmp(argv[optind], "small") && strcmp(argv[optind], "sphere"))) {
        fputs(scene2c_help, stderr);
        return 2;
    }
    host_scene hs;
    const int small = !strcmp(argv[optind], "small"), sphere = !strcmp(argv[optind], "sphere");
    if (!(sphere  ? scene_reference(&hs, SHADE_FLAT)
          : small ? scene_small(&hs, SHADE_FLAT, (uint16_t)w, (uint16_t)h)
                  : scene_demo(&hs, SHADE_FLAT, (uint16_t)w, (uint16_t)h))) {
        fprintf(stderr, "scanshade scene2c: out of memory\n");
        return 1;
    }
    outfile of;
    if (outfile_open(&of, out ? out : "-") != 0) {
        fprintf(stderr, "scanshade scene2c: cannot write %s: %s\n", out, strerror(errno));
        scene_free(&hs);
        return 1;
    }
    FILE *f = of.f;
    const shade_scene *s = &hs.scene;
    fprintf(f, "/* %s: the '%s' scene for %ux%u, generated by scanshade scene2c. */\n", name, argv[optind], w, h);
    fprintf(f, "#include \"scanshade/render.h\"\n\n");
    size_t flash = 0;
    for (unsigned i = 0; i < s->object_count; i++) {
        char mn[96];
        snprintf(mn, sizeof mn, "%s_mesh%u", name, i);
        emit_mesh(f, mn, s->objects[i].mesh, 1, 0);
        flash += mesh_flash(s->objects[i].mesh, 0);
    }
    fprintf(f, "static const shade_object %s_objects[%u] = {\n", name, s->object_count);
    for (unsigned i = 0; i < s->object_count; i++) {
        const shade_material *mt = &s->objects[i].material;
        fprintf(f, "    {&%s_mesh%u, ", name, i);
        emit_transform(f, &s->objects[i].model);
        fprintf(f, ", {{%d, %d, %d}, %d, %d, %d, %u}},\n", mt->colour.r, mt->colour.g, mt->colour.b, mt->ambient,
                mt->diffuse, mt->specular, mt->shininess);
    }
    fprintf(f, "};\n\nstatic const shade_light %s_lights[%u] = {\n", name, s->light_count);
    for (unsigned i = 0; i < s->light_count; i++) {
        const shade_light *l = &s->lights[i];
        fprintf(f, "    {%s, {%d, %d, %d}, {%d, %d, %d}},\n",
                l->kind == SHADE_LIGHT_POINT ? "SHADE_LIGHT_POINT" : "SHADE_LIGHT_DIRECTIONAL", l->vec.x, l->vec.y,
                l->vec.z, l->colour.r, l->colour.g, l->colour.b);
    }
    fprintf(f, "};\n\nconst shade_scene %s = {\n    %s_objects, %u, %s_lights, %u,\n    {%d, %d, %d}, {%u, %u, %u},\n    {",
            name, name, s->object_count, name, s->light_count, s->ambient.r, s->ambient.g, s->ambient.b,
            s->background[0], s->background[1], s->background[2]);
    emit_transform(f, &s->camera.view);
    fprintf(f, ", %d, %d, %d},\n    SHADE_FLAT, %uu\n};\n", s->camera.tan_half_x, s->camera.tan_half_y, s->camera.near,
            s->flags);
    /* the work area this scene needs at this size in RGB565, the most any mode (and any step of
     * a spin) needs: shade_measure finds each exactly, since the firmware draws
     * exactly these */
    size_t work = 0;
    shade_object turned[SHADE_MAX_OBJECTS];
    for (int k = 0; k < 3 * spin; k++) {
        const int mode = k % 3;
        shade_scene probe = *s;
        probe.shading = (shade_shading)mode;
        /* turned as the spinning firmware turns them */
        shade_turn_objects(turned, s->objects, s->object_count, (uint32_t)(k / 3) * 65536u / (uint32_t)spin);
        probe.objects = turned;
        const shade_target t = {(uint16_t)w, (uint16_t)h, SHADE_RGB565, NULL};
        size_t bytes = 0;
        shade_measure(&probe, &t, &bytes);
        work = bytes > work ? bytes : work;
    }
    fprintf(f, "\n/* the renderer's work area for this scene, %ux%u RGB565, any mode */\n", w, h);
    fprintf(f, "uint8_t %s_work[%zu] __attribute__((aligned(8)));\n", name, work);
    fprintf(f, "const uint32_t %s_work_size = %zu;\n", name, work);
    if (outfile_close(&of) != 0) {
        fprintf(stderr, "scanshade scene2c: cannot write %s: %s\n", out ? out : "stdout", strerror(errno));
        scene_free(&hs);
        return 1;
    }
    fprintf(stderr, "scene2c: '%s' at %ux%u -> %s: %u objects, %zu bytes of mesh data, %zu bytes of work area\n",
            argv[optind], w, h, out ? out : "stdout", s->object_count, flash, work);
    scene_free(&hs);
    return 0;
}

static const char mesh2c_help[] =
    "usage: scanshade mesh2c MODEL -o MESH.c [--name NAME] [--quantise] [loader options]\n"
    "  writes the mesh as const fixed-point arrays (flash on a device) and a shade_mesh NAME\n";

int cmd_mesh2c(int argc, char **argv)
{
    model_opts o;
    const int pr = model_parse(argc, argv, &o, "mesh2c", mesh2c_help, G_LOADER | G_NAME | G_OUT);
    if (pr == 1)
        return 0;
    if (pr)
        return 2;
    const char *name = o.name ? o.name : "mesh";
    for (const char *c = name; *c; c++)
        if (!(isalnum((unsigned char)*c) || *c == '_') || (c == name && isdigit((unsigned char)*c))) {
            fprintf(stderr, "scanshade mesh2c: --name must be a C identifier\n");
            return 2;
        }
    host_mesh m;
    mesh_info info;
    if (model_load(&o, &m, &info))
        return 1;
    outfile of;
    if (outfile_open(&of, o.out ? o.out : "-") != 0) {
        fprintf(stderr, "scanshade mesh2c: cannot write %s: %s\n", o.out, strerror(errno));
        shapes_free(&m);
        return 1;
    }
    FILE *f = of.f;
    const shade_mesh *me = &m.mesh;
    const uint32_t nidx = shade_mesh_poly_first(me, me->polygon_count);
    fprintf(f, "/* %s: generated by scanshade mesh2c from %s. %u vertices, %u polygons. */\n", name, o.model,
            me->vertex_count, me->polygon_count);
    fprintf(f, "#include \"scanshade/mesh.h\"\n\n");
    emit_mesh(f, name, me, 0, o.quantise);
    const size_t flash = mesh_flash(me, o.quantise);
    if (outfile_close(&of) != 0) {
        fprintf(stderr, "scanshade mesh2c: cannot write %s: %s\n", o.out ? o.out : "stdout", strerror(errno));
        shapes_free(&m);
        return 1;
    }
    /* MESH.c gets MESH.h beside it, with the declaration a program includes */
    const size_t olen = o.out ? strlen(o.out) : 0;
    if (olen > 2 && !strcmp(o.out + olen - 2, ".c")) {
        char hpath[4200];
        snprintf(hpath, sizeof hpath, "%.*s.h", (int)(olen - 2), o.out);
        outfile hf;
        int bad = outfile_open(&hf, hpath) != 0;
        if (!bad) {
            fprintf(hf.f, "/* %s: generated by scanshade mesh2c from %s. */\n#ifndef MESH2C_%s_H\n#define MESH2C_%s_H\n"
                    "#include \"scanshade/mesh.h\"\nextern const shade_mesh %s;\n#endif\n", name, o.model, name, name, name);
            bad = outfile_close(&hf) != 0;
        }
        if (bad) {
            fprintf(stderr, "scanshade mesh2c: cannot write %s: %s\n", hpath, strerror(errno));
            shapes_free(&m);
            return 1;
        }
    }
    const uint32_t starts = uniform_poly_size(me) ? 0 : (me->polygon_count + 1u) * 4u;
    fprintf(stderr, "mesh2c: %s -> %s: %u vertices, %u polygons, %zu bytes of const data "
            "(positions %zu, normals %zu, face normals and offsets %zu, indices %u, polygon starts %u)\n", o.model,
            o.out ? o.out : "stdout", me->vertex_count, me->polygon_count, flash,
            me->vertex_count * (o.quantise ? sizeof(shade_vec3_q15) : sizeof(shade_vec3)),
            me->vertex_count * sizeof(shade_vec3_q14), me->polygon_count * (sizeof(shade_vec3_q14) + sizeof(int32_t)),
            nidx * 2u, starts);
    shapes_free(&m);
    return 0;
}
