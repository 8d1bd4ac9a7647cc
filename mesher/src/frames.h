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

/* The angle (degrees) of a squared chord between unit vectors. */
double tt_chord2_deg_(double chord2);

/* The rotation of one double-reflection step when the unit slab direction
 * d = norm(x1 - x0) is known (d = 0: a degenerate slab, first reflection
 * skipped): u1 = R2 R1 u0, R1 the reflection by d, R2 the one by
 * v = t1 - R1 t0 (so that R2 R1 t0 = t1).  R is orthogonal: u1 is unit and
 * perpendicular to t1 as far as u0 is to t0, up to rounding. */
static inline void tt_rmf_rotate_(const double d[3], const double t0[3], const double u0[3],
                                  const double t1[3], double u1[3])
{
    double r[3] = {u0[0], u0[1], u0[2]}, t[3] = {t0[0], t0[1], t0[2]};
    double a = 2 * v3_dot(d, r), b = 2 * v3_dot(d, t);
    v3_axpy(-a, d, r);
    v3_axpy(-b, d, t);
    double v[3];
    v3_sub(t1, t, v);
    double c2 = v3_norm2(v);
    if (c2 > 1e-300) /* else t1 == R1 t0: no second reflection */
        v3_axpy(-(2.0 / c2) * v3_dot(v, r), v, r);
    v3_copy(r, u1);
}

/* u made perpendicular to unit t and unit (one Newton step), against the
 * drift of rounding; far from unit (cannot happen for the tiler's frames)
 * normalised, or any perpendicular when it vanishes.  (Copies in the
 * fallback: no address of the caller's vectors escapes, they can stay in
 * registers.) */
static inline void tt_frame_fix_(const double t[3], double u[3])
{
    v3_axpy(-v3_dot(u, t), t, u);
    double l2 = v3_norm2(u);
    if (fabs(l2 - 1) < 1e-3) {
        v3_scale(u, 1.5 - 0.5 * l2);
    } else {
        double q[3] = {u[0], u[1], u[2]}, n[3] = {t[0], t[1], t[2]};
        if (!v3_normalize_if(q, 1e-24))
            tt_perpendicular_(n, q);
        v3_copy(q, u);
    }
}

/* One step with the drift removed: u1 unit and perpendicular to t1. */
static inline void tt_rmf_step_unit_(const double d[3], const double t0[3], const double u0[3],
                                     const double t1[3], double u1[3])
{
    tt_rmf_rotate_(d, t0, u0, t1, u1);
    tt_frame_fix_(t1, u1);
}

/* One double-reflection step: frame (t0, u0) at x0 to tangent t1 at x1;
 * writes u1 (unit, perpendicular to t1).  x1 == x0 skips the first
 * reflection; t1 == the reflected t0 skips the second. */
static inline void tt_rmf_step_(const double x0[3], const double t0[3], const double u0[3],
                                const double x1[3], const double t1[3], double u1[3])
{
    double v1[3];
    v3_sub(x1, x0, v1);
    if (!v3_normalize_if(v1, 1e-300))
        v1[0] = v1[1] = v1[2] = 0; /* x1 == x0: no first reflection */
    tt_rmf_step_unit_(v1, t0, u0, t1, u1);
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

/* The same for frames whose up vector is perpendicular to the normal (a
 * square's frame: uA . nA = 0): the minimal rotation is then
 * R uA = uA - (uA . nB) / (1 + c) (nA + nB), c = nA . nB (the value of
 * tt_rotate_min_ to rounding, a third of the work). */
static inline double tt_twist_chord2_perp_(const double nA[3], const double uA[3],
                                           const double nB[3], const double uB[3])
{
    double c = v3_dot(nA, nB);
    if (c < -1.0 + 1e-12) { /* copies, as in tt_frame_fix_ */
        double a[3] = {nA[0], nA[1], nA[2]}, b[3] = {uA[0], uA[1], uA[2]},
               x[3] = {nB[0], nB[1], nB[2]}, y[3] = {uB[0], uB[1], uB[2]};
        return tt_twist_chord2_(a, b, x, y);
    }
    double g = v3_dot(uA, nB) / (1.0 + c), o[3];
    for (int j = 0; j < 3; j++)
        o[j] = uA[j] - uB[j] - g * (nA[j] + nB[j]);
    return v3_norm2(o);
}

#endif
