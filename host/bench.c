/* bench.c - `make bench`: figures for the reference scene, one per line as
 *     bench: NAME VALUE UNIT
 * Instruction counts come from valgrind's callgrind, which counts instructions exactly: a run
 * of 11 frames minus a run of 1 frame, divided by 10, so set-up (mesh generation, process
 * start) cancels. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene.h"

static const char *const mode_name[3] = {"flat", "gouraud", "phong"};

static int null_row(void *u, uint16_t y, const uint8_t *px, uint16_t w)
{
    (void)u, (void)y, (void)px, (void)w;
    return 0;
}

/* Renders `frames` frames of the reference scene; returns the last frame's stats. */
static int render_frames(shade_shading mode, int frames, shade_stats *st, size_t *worst, size_t *measured)
{
    host_scene hs;
    if (!scene_reference(&hs, mode))
        return -1;
    shade_work_dims d;
    shade_scene_dims(&hs.scene, 320, 240, SHADE_RGB565, &d);
    *worst = shade_work_size(&d);
    void *work = aligned_alloc(8, (*worst + 7) & ~(size_t)7);
    const shade_sink sink = {NULL, NULL, null_row, NULL};
    const shade_target t = {320, 240, SHADE_RGB565, &sink};
    int rc = work ? 0 : -1;
    for (int i = 0; i < frames && rc == 0; i++)
        rc = shade_render(&hs.scene, &t, work, *worst, st) == SHADE_OK ? 0 : -1;
    d.edges = st->edges_needed;
    *measured = shade_work_size(&d);
    free(work);
    scene_free(&hs);
    return rc;
}

/* Instructions of `self --child MODE FRAMES` under callgrind, or -1. */
static long long callgrind(const char *self, int mode, int frames)
{
    char out[64], cmd[1024];
    snprintf(out, sizeof out, "/tmp/scanshade-cg.%d.%d.%d", (int)getpid(), mode, frames);
    snprintf(cmd, sizeof cmd,
             "valgrind --tool=callgrind --callgrind-out-file=%s %s --child %d %d >/dev/null 2>&1",
             out, self, mode, frames);
    if (system(cmd) != 0)
        return -1;
    FILE *f = fopen(out, "r");
    if (!f)
        return -1;
    char line[512];
    long long total = -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "summary: %lld", &total) == 1 || sscanf(line, "totals: %lld", &total) == 1)
            break;
    fclose(f);
    remove(out);
    return total;
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--child") == 0) {
        shade_stats st;
        size_t a, b;
        return render_frames((shade_shading)atoi(argv[2]), atoi(argv[3]), &st, &a, &b) ? 1 : 0;
    }
    printf("bench: scene reference-sphere-16x32 (561 vertices, 960 triangles), 320x240 RGB565\n");
    for (int m = 0; m < 3; m++) {
        shade_stats st;
        size_t worst, measured;
        if (render_frames((shade_shading)m, 1, &st, &worst, &measured)) {
            fprintf(stderr, "bench: render failed\n");
            return 1;
        }
        const long long one = callgrind(argv[0], m, 1), eleven = callgrind(argv[0], m, 11);
        printf("bench: %s_covered_pixels %u px\n", mode_name[m], st.pixels_covered);
        if (one < 0 || eleven < 0) {
            printf("bench: %s_instructions_per_frame unavailable (valgrind failed)\n", mode_name[m]);
        } else {
            const double per_frame = (double)(eleven - one) / 10.0;
            printf("bench: %s_instructions_per_frame %.0f instr\n", mode_name[m], per_frame);
            printf("bench: %s_instructions_per_covered_pixel %.2f instr/px\n", mode_name[m],
                   per_frame / st.pixels_covered);
        }
        printf("bench: %s_work_area_measured %zu bytes (%u active edges at most)\n", mode_name[m],
               measured, st.edges_needed);
        printf("bench: %s_work_area_worst_case %zu bytes\n", mode_name[m], worst);
    }
    return 0;
}
