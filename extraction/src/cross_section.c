/* The plane of a centreline cross-section and the median of its ray
 * lengths: shared by the lumen radii (radii.c) and the outer wall
 * (outer_wall.c), which cast their rays in the same plane. */
#include "extract_internal.h"

#include <math.h>

static int unit(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(l > 0))
        return 0;
    for (int a = 0; a < 3; ++a)
        v[a] /= l;
    return 1;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

int tt_section_plane_(const double tangent[3], double t[3], double e1[3], double e2[3])
{
    for (int a = 0; a < 3; ++a)
        t[a] = tangent[a];
    int ok = unit(t);
    double h[3] = {1, 0, 0}; /* the axis least along t */
    if (fabs(t[0]) > 0.9) {
        h[0] = 0;
        h[1] = 1;
    }
    cross(h, t, e1);
    unit(e1);
    cross(t, e1, e2);
    return ok;
}

int tt_cmp_double_(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double tt_median_(double *v, size_t n)
{
    qsort(v, n, sizeof *v, tt_cmp_double_);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
