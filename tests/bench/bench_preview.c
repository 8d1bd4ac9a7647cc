/* bench_preview: time tt_render_preview on a 512 x 512 x 300 CT-sized volume
 * with a 10^6-triangle surface (target: about 1 s), axial and tilted, and the
 * surface alone.  Prints figures; `bench_preview DIR` also leaves the PNGs
 * in DIR for a look.  Median of 3 runs each. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"
#include "../tt_tube_fixture.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PI 3.14159265358979323846

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* A helical vessel of radius r around the z axis: n points per ring, rings
 * along z, quads (so 2 n (rings - 1) triangles). */
typedef struct { double r; unsigned rings; } vessel;

static void vessel_ring(void *user, unsigned i, double c[3], double *r)
{
    const vessel *v = user;
    double z = -140.0 + 280.0 * i / (v->rings - 1);
    c[0] = 40 * cos(z / 60), c[1] = 25 * sin(z / 60), c[2] = z;
    *r = v->r;
}

static int make_vessel(tt_context *ctx, tt_mesh *m, unsigned n, unsigned rings, double r)
{
    vessel v = {r, rings};
    tt_tube_fixture t = {n, rings, vessel_ring, &v, 0, 0};
    return tt_tube_fixture_build(ctx, &t, m) ? -1 : 0;
}

/* 512 x 512 x 300 at 0.7 x 0.7 x 1 mm, centred on 0: soft tissue with a
 * little texture, a bright "bone" column and the contrast-filled vessel. */
static int make_volume(tt_volume *v, double tilt_deg)
{
    memset(v, 0, sizeof *v);
    v->dim[0] = v->dim[1] = 512;
    v->dim[2] = 300;
    v->spacing[0] = v->spacing[1] = 0.7;
    v->spacing[2] = 1.0;
    double a = tilt_deg * PI / 180;
    double R[9] = {1, 0, 0, 0, cos(a), -sin(a), 0, sin(a), cos(a)};
    memcpy(v->direction, R, sizeof R);
    double half[3] = {255.5 * 0.7, 255.5 * 0.7, 149.5};
    for (int r = 0; r < 3; r++)
        v->origin[r] = -(R[3 * r] * half[0] + R[3 * r + 1] * half[1] + R[3 * r + 2] * half[2]);
    size_t n = v->dim[0] * v->dim[1] * v->dim[2];
    v->data = malloc(n * sizeof(float));
    if (!v->data)
        return -1;
    for (size_t k = 0; k < v->dim[2]; k++)
        for (size_t j = 0; j < v->dim[1]; j++)
            for (size_t i = 0; i < v->dim[0]; i++) {
                double idx[3] = {i * 0.7, j * 0.7, k * 1.0}, p[3];
                for (int r = 0; r < 3; r++)
                    p[r] = v->origin[r] + R[3 * r] * idx[0] + R[3 * r + 1] * idx[1] + R[3 * r + 2] * idx[2];
                double body = (p[0] * p[0]) / (170.0 * 170.0) + (p[1] * p[1]) / (120.0 * 120.0);
                float val = body < 1 ? 40.0f + 15.0f * (float)sin(p[0] * 0.3 + p[1] * 0.2 + p[2] * 0.1) : -1000.0f;
                double bx = p[0], by = p[1] - 60;
                if (bx * bx + by * by < 15 * 15)
                    val = 900;
                double cx = 40 * cos(p[2] / 60), cy = 25 * sin(p[2] / 60);
                double dx = p[0] - cx, dy = p[1] - cy;
                if (dx * dx + dy * dy < 8 * 8 && fabs(p[2]) < 140)
                    val = 380;
                v->data[i + v->dim[0] * (j + v->dim[1] * k)] = val;
            }
    return 0;
}

static double time_render(tt_context *ctx, const tt_volume *v, const tt_mesh *m, const char *path)
{
    double t[3];
    for (int r = 0; r < 3; r++) {
        double t0 = now();
        if (tt_render_preview(ctx, v, m, NULL, path)) {
            fprintf(stderr, "bench_preview: %s\n", tt_context_message(ctx));
            exit(1);
        }
        t[r] = now() - t0;
    }
    qsort(t, 3, sizeof t[0], cmp);
    return t[1];
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "/tmp";
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    if (!ctx || make_vessel(ctx, &m, 500, 1001, 8.0)) /* 500 x 1000 quads = 10^6 triangles */
        return 1;
    char path[4096];
    printf("surface: %zu points, %zu triangles\n", m.point_count, 2 * m.face_count);
    for (int tilt = 0; tilt <= 1; tilt++) {
        tt_volume v;
        if (make_volume(&v, tilt ? 15.0 : 0.0))
            return 1;
        tt_preview_layout L;
        tt_preview_layout_for(ctx, &v, &m, NULL, &L);
        snprintf(path, sizeof path, "%s/bench_preview_%s.png", dir, tilt ? "tilted" : "axial");
        double t = time_render(ctx, &v, &m, path);
        printf("%-7s volume 512x512x300 + surface: %.3f s (picture %ux%u, %.3f mm/pixel) -> %s\n",
               tilt ? "tilted" : "axial", t, L.picture_width, L.height, L.mm_per_pixel, path);
        snprintf(path, sizeof path, "%s/bench_preview_%s_mip.png", dir, tilt ? "tilted" : "axial");
        double t0 = now();
        tt_render_preview(ctx, &v, NULL, NULL, path);
        printf("%-7s volume only: %.3f s\n", tilt ? "tilted" : "axial", now() - t0);
        free(v.data);
    }
    snprintf(path, sizeof path, "%s/bench_preview_surface.png", dir);
    printf("surface only: %.3f s -> %s\n", time_render(ctx, NULL, &m, path), path);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
