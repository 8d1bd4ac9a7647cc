/* Geometry and sampling of a working box (extract_internal.h). */
#include "extract_internal.h"

#include <math.h>

void tt_grid_snap_spacing_(double spacing[3])
{
    /* pairs within the tolerance of each other, transitively (a 3-axis
     * cluster takes the mean of all three) */
    int grp[3] = {0, 1, 2};
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            if (fabs(spacing[a] - spacing[b]) <=
                TT_GEOMETRY_TOL_ * fmax(spacing[a], spacing[b]))
                grp[b] = grp[a];
    double mean[3] = {0, 0, 0};
    int cnt[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) {
        mean[grp[a]] += spacing[a];
        cnt[grp[a]]++;
    }
    for (int a = 0; a < 3; ++a)
        spacing[a] = mean[grp[a]] / cnt[grp[a]];
}

void tt_grid_to_lps_(const tt_grid_ *g, const double ijk[3], double lps[3])
{
    for (int r = 0; r < 3; ++r) {
        double s = g->origin[r];
        for (int c = 0; c < 3; ++c)
            s += g->direction[3 * r + c] * g->spacing[c] * ijk[c];
        lps[r] = s;
    }
}

int tt_grid_from_lps_(const tt_grid_ *g, const double lps[3], double ijk[3])
{
    const double *m = g->direction;
    double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                 m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (fabs(det) < 1e-12)
        return 0;
    double inv[9] = {
        (m[4] * m[8] - m[5] * m[7]) / det, (m[2] * m[7] - m[1] * m[8]) / det,
        (m[1] * m[5] - m[2] * m[4]) / det, (m[5] * m[6] - m[3] * m[8]) / det,
        (m[0] * m[8] - m[2] * m[6]) / det, (m[2] * m[3] - m[0] * m[5]) / det,
        (m[3] * m[7] - m[4] * m[6]) / det, (m[1] * m[6] - m[0] * m[7]) / det,
        (m[0] * m[4] - m[1] * m[3]) / det};
    double d[3] = {lps[0] - g->origin[0], lps[1] - g->origin[1], lps[2] - g->origin[2]};
    for (int r = 0; r < 3; ++r)
        ijk[r] = (inv[3 * r] * d[0] + inv[3 * r + 1] * d[1] + inv[3 * r + 2] * d[2]) / g->spacing[r];
    return 1;
}

float tt_grid_sample_(const tt_grid_ *g, const float *f, const double ijk[3], float outside)
{
    size_t i0[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        double x = ijk[a];
        if (!(x >= 0.0) || x > (double)(g->dim[a] - 1))
            return outside;
        double fl = floor(x);
        i0[a] = (size_t)fl;
        t[a] = x - fl;
        if (i0[a] + 1 >= g->dim[a]) { /* on the last centre */
            i0[a] = g->dim[a] > 1 ? g->dim[a] - 2 : 0;
            t[a] = g->dim[a] > 1 ? 1.0 : 0.0;
        }
    }
    const size_t sx = 1, sy = g->dim[0], sz = g->dim[0] * g->dim[1];
    const size_t dx = g->dim[0] > 1 ? sx : 0, dy = g->dim[1] > 1 ? sy : 0,
                 dz = g->dim[2] > 1 ? sz : 0;
    const float *p = f + i0[0] + sy * i0[1] + sz * i0[2];
    double c00 = p[0] * (1 - t[0]) + p[dx] * t[0];
    double c10 = p[dy] * (1 - t[0]) + p[dy + dx] * t[0];
    double c01 = p[dz] * (1 - t[0]) + p[dz + dx] * t[0];
    double c11 = p[dz + dy] * (1 - t[0]) + p[dz + dy + dx] * t[0];
    double c0 = c00 * (1 - t[1]) + c10 * t[1];
    double c1 = c01 * (1 - t[1]) + c11 * t[1];
    return (float)(c0 * (1 - t[2]) + c1 * t[2]);
}

double tt_now_(void)
{
    return tt_clock_seconds();
}
