/* Private to mesher/: tiny 3-vector helpers on double[3] (header-only, inline). */
#ifndef TT_VEC3_H
#define TT_VEC3_H

#include <math.h>

static inline double v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void v3_sub(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}
static inline void v3_add(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] + b[0], o[1] = a[1] + b[1], o[2] = a[2] + b[2];
}
static inline void v3_cross(const double a[3], const double b[3], double o[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    o[0] = x, o[1] = y, o[2] = z;
}
static inline void v3_copy(const double a[3], double o[3]) { o[0] = a[0], o[1] = a[1], o[2] = a[2]; }
static inline void v3_scale(double a[3], double s) { a[0] *= s, a[1] *= s, a[2] *= s; }
static inline double v3_norm2(const double a[3]) { return v3_dot(a, a); }
/* o += s * a */
static inline void v3_axpy(double s, const double a[3], double o[3])
{
    o[0] += s * a[0], o[1] += s * a[1], o[2] += s * a[2];
}
/* Normalise in place when |a|^2 > tiny2; returns 1 on success, 0 (a unchanged) otherwise. */
static inline int v3_normalize_if(double a[3], double tiny2)
{
    double l2 = v3_norm2(a);
    if (!(l2 > tiny2))
        return 0;
    v3_scale(a, 1.0 / sqrt(l2));
    return 1;
}

#endif
