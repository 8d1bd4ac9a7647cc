/* Private to mesher/: up-vector propagation (paper §2.3.4) — rotation-
 * minimising frames by double reflection (Wang, Juettler, Zheng, Liu 2008,
 * "Computation of rotation minimizing frames", ACM TOG 27(1)), the minimal
 * rotation between two directions, and the twist measure of the statistics.
 * The per-slab steps are inline here (the tiler's hot loop); the rest is in
 * frames.c. */
#ifndef TT_FRAMES_H
#define TT_FRAMES_H

#include <stddef.h>

#include "vec3.h"

/* A deterministic unit vector perpendicular to unit n: n x e, e the world
 * axis least aligned with n. */
void tt_perpendicular_(const double n[3], double u[3]);

/* One double-reflection step: frame (t0, u0) at x0 to tangent t1 at x1;
 * writes u1 (unit, perpendicular to t1).  x1 == x0 skips the first
 * reflection; t1 == the reflected t0 skips the second. */
void tt_rmf_step_(const double x0[3], const double t0[3], const double u0[3], const double x1[3],
                  const double t1[3], double u1[3]);

/* The angle (degrees) of a squared chord between unit vectors. */
double tt_chord2_deg_(double chord2);

/* The same step when the unit slab direction d = norm(x1 - x0) is known
 * (d == NULL: a degenerate slab, first reflection skipped).  The result is
 * re-orthogonalised against t1 and renormalised (one Newton step: |u| is
 * 1 to rounding), so frames do not drift over long segments. */
static inline void tt_rmf_step_unit_(const double *d, const double t0[3], const double u0[3],
                                     const double t1[3], double u1[3])
{
    double r[3] = {u0[0], u0[1], u0[2]}, t[3] = {t0[0], t0[1], t0[2]};
    if (d) {
        double a = 2 * v3_dot(d, r), b = 2 * v3_dot(d, t);
        v3_axpy(-a, d, r);
        v3_axpy(-b, d, t);
    }
    double v2[3];
    v3_sub(t1, t, v2);
    double c2 = v3_norm2(v2);
    if (c2 > 1e-300)
        v3_axpy(-2.0 * v3_dot(v2, r) / c2, v2, r);
    v3_axpy(-v3_dot(r, t1), t1, r);
    double l2 = v3_norm2(r);
    if (!(fabs(l2 - 1) < 1e-3)) { /* cannot happen for unit input; stay safe */
        if (!v3_normalize_if(r, 1e-24))
            tt_perpendicular_(t1, r);
    } else {
        v3_scale(r, 1.5 - 0.5 * l2);
    }
    v3_copy(r, u1);
}

/* out = R(a -> b) v, R the rotation about a x b by the angle between unit
 * vectors a and b (a ~ -b: 180 degrees about an axis perpendicular to a). */
static inline void tt_rotate_min_(const double a[3], const double b[3], const double v[3],
                                  double out[3])
{
    double c = v3_dot(a, b);
    double o[3];
    if (c < -1.0 + 1e-12) { /* antiparallel: half turn about p, p perpendicular to a */
        double p[3];
        tt_perpendicular_(a, p);
        double s = 2.0 * v3_dot(p, v);
        o[0] = s * p[0] - v[0], o[1] = s * p[1] - v[1], o[2] = s * p[2] - v[2];
    } else {
        double k[3], kv[3];
        v3_cross(a, b, k);
        v3_cross(k, v, kv);
        double f = v3_dot(k, v) / (1.0 + c);
        o[0] = c * v[0] + kv[0] + f * k[0];
        o[1] = c * v[1] + kv[1] + f * k[1];
        o[2] = c * v[2] + kv[2] + f * k[2];
    }
    v3_copy(o, out);
}

/* Twist between two squares (nA, uA) -> (nB, uB): |R(nA -> nB) uA - uB|^2,
 * the squared chord of the rotation left after removing the minimal
 * rotation between the ring normals (exact for small angles). */
static inline double tt_twist_chord2_(const double nA[3], const double uA[3], const double nB[3],
                                      const double uB[3])
{
    double r[3], d[3];
    tt_rotate_min_(nA, nB, uA, r);
    v3_sub(r, uB, d);
    return v3_norm2(d);
}

#endif
