/* 3-D thinning (tt_thin): shapes whose skeletons we know. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <stdlib.h>
#include <string.h>

#define IDX(x, y, z) ((size_t)(x) + dim[0] * ((size_t)(y) + dim[1] * (size_t)(z)))

/* 26-connected components of mask; *ends = voxels with one neighbour,
 * *junctions = voxels with >= 3. */
static int count_components(const size_t dim[3], const uint8_t *m, int *ends, int *junctions)
{
    size_t n = dim[0] * dim[1] * dim[2];
    int *lab = calloc(n, sizeof *lab);
    size_t *q = malloc(n * sizeof *q);
    int comps = 0;
    *ends = *junctions = 0;
    for (size_t s = 0; s < n; ++s) {
        if (!m[s])
            continue;
        int nb = 0;
        long x = (long)(s % dim[0]), y = (long)((s / dim[0]) % dim[1]), z = (long)(s / (dim[0] * dim[1]));
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if ((dx || dy || dz) && x + dx >= 0 && y + dy >= 0 && z + dz >= 0 &&
                        x + dx < (long)dim[0] && y + dy < (long)dim[1] && z + dz < (long)dim[2] &&
                        m[IDX(x + dx, y + dy, z + dz)])
                        nb++;
        *ends += nb == 1;
        *junctions += nb >= 3;
        if (lab[s])
            continue;
        comps++;
        size_t h = 0, t = 0;
        q[t++] = s;
        lab[s] = comps;
        while (h < t) {
            size_t i = q[h++];
            long a = (long)(i % dim[0]), b = (long)((i / dim[0]) % dim[1]), c = (long)(i / (dim[0] * dim[1]));
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        long u = a + dx, v = b + dy, w = c + dz;
                        if (u < 0 || v < 0 || w < 0 || u >= (long)dim[0] || v >= (long)dim[1] ||
                            w >= (long)dim[2])
                            continue;
                        size_t j = IDX(u, v, w);
                        if (m[j] && !lab[j]) {
                            lab[j] = comps;
                            q[t++] = j;
                        }
                    }
        }
    }
    free(lab);
    free(q);
    return comps;
}

static void cylinder(const size_t dim[3], uint8_t *m, double cx, double cy, double r, size_t z0,
                     size_t z1)
{
    for (size_t z = z0; z < z1; ++z)
        for (size_t y = 0; y < dim[1]; ++y)
            for (size_t x = 0; x < dim[0]; ++x)
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r)
                    m[IDX(x, y, z)] = 1;
}

TEST(thin_cylinder_to_line)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t dim[3] = {24, 24, 40};
    uint8_t *m = calloc(dim[0] * dim[1] * dim[2], 1);
    cylinder(dim, m, 11.5, 11.5, 6.0, 4, 36);
    size_t left = 0;
    CHECK_OK(ctx, tt_thin(ctx, dim, m, &left));
    int ends, junctions;
    CHECK_EQ(count_components(dim, m, &ends, &junctions), 1);
    CHECK_EQ(ends, 2);
    CHECK_EQ(junctions, 0);
    /* one voxel per slice, near the axis, over most of the length */
    CHECK_MSG(left >= 20 && left <= 34, "left %zu", left);
    for (size_t i = 0; i < dim[0] * dim[1] * dim[2]; ++i)
        if (m[i]) {
            double x = (double)(i % dim[0]), y = (double)((i / dim[0]) % dim[1]);
            CHECK(fabs(x - 11.5) <= 1.0 && fabs(y - 11.5) <= 1.0);
        }
    free(m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(thin_torus_keeps_loop)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t dim[3] = {40, 40, 16};
    uint8_t *m = calloc(dim[0] * dim[1] * dim[2], 1);
    for (size_t z = 0; z < dim[2]; ++z)
        for (size_t y = 0; y < dim[1]; ++y)
            for (size_t x = 0; x < dim[0]; ++x) {
                double dx = x - 19.5, dy = y - 19.5, dz = z - 7.5;
                double rho = sqrt(dx * dx + dy * dy) - 12.0;
                if (rho * rho + dz * dz <= 16.0)
                    m[IDX(x, y, z)] = 1;
            }
    size_t left = 0;
    CHECK_OK(ctx, tt_thin(ctx, dim, m, &left));
    int ends, junctions;
    CHECK_EQ(count_components(dim, m, &ends, &junctions), 1);
    CHECK_EQ(ends, 0); /* a closed loop: no free end */
    CHECK(left >= 40); /* a circle of radius 12 voxels, not collapsed */
    /* the hole is still there: the centre column is background and the
     * loop goes around it (a point on each side) */
    int px = 0, nx = 0;
    for (size_t i = 0; i < dim[0] * dim[1] * dim[2]; ++i)
        if (m[i]) {
            double x = (double)(i % dim[0]) - 19.5;
            px += x > 8;
            nx += x < -8;
        }
    CHECK(px > 0 && nx > 0);
    free(m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(thin_y_three_branches)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t dim[3] = {48, 24, 48};
    uint8_t *m = calloc(dim[0] * dim[1] * dim[2], 1);
    /* a trunk along z up to z = 24, two arms to (8, 44) and (40, 44) */
    const double seg[3][4] = {{24, 4, 24, 24}, {24, 24, 8, 44}, {24, 24, 40, 44}};
    for (size_t z = 0; z < dim[2]; ++z)
        for (size_t y = 0; y < dim[1]; ++y)
            for (size_t x = 0; x < dim[0]; ++x)
                for (int s = 0; s < 3; ++s) {
                    double ax = seg[s][0], az = seg[s][1], bx = seg[s][2], bz = seg[s][3];
                    double vx = bx - ax, vz = bz - az, wx = x - ax, wz = z - az;
                    double t = (wx * vx + wz * vz) / (vx * vx + vz * vz);
                    t = t < 0 ? 0 : t > 1 ? 1 : t;
                    double dx = wx - t * vx, dz = wz - t * vz, dy = y - 11.5;
                    if (dx * dx + dy * dy + dz * dz <= 16.0)
                        m[IDX(x, y, z)] = 1;
                }
    CHECK_OK(ctx, tt_thin(ctx, dim, m, NULL));
    int ends, junctions;
    CHECK_EQ(count_components(dim, m, &ends, &junctions), 1);
    CHECK_EQ(ends, 3);
    CHECK(junctions >= 1 && junctions <= 4);
    free(m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(thin_empty_and_tiny)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t dim[3] = {5, 5, 5};
    uint8_t m[125] = {0};
    size_t left = 99;
    CHECK_OK(ctx, tt_thin(ctx, dim, m, &left));
    CHECK_EQ(left, 0);
    /* a solid 3x3x3 cube becomes one voxel (simply connected, no ends kept) */
    for (int z = 1; z < 4; ++z)
        for (int y = 1; y < 4; ++y)
            for (int x = 1; x < 4; ++x)
                m[x + 5 * (y + 5 * z)] = 1;
    CHECK_OK(ctx, tt_thin(ctx, dim, m, &left));
    CHECK(left >= 1 && left <= 3);
    tt_context_destroy(ctx);
    return 0;
}
