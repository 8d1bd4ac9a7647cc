/* Private to mesher/: up-vector propagation (paper §2.3.4) — rotation-
 * minimising frames by double reflection (Wang, Juettler, Zheng, Liu 2008,
 * "Computation of rotation minimizing frames", ACM TOG 27(1)), the minimal
 * rotation between two directions, and the twist measure of the statistics. */
#ifndef TT_FRAMES_H
#define TT_FRAMES_H

/* A deterministic unit vector perpendicular to unit n: n x e, e the world
 * axis least aligned with n. */
void tt_perpendicular_(const double n[3], double u[3]);

/* One double-reflection step: frame (t0, u0) at x0 to tangent t1 at x1;
 * writes u1 (unit, perpendicular to t1).  x1 == x0 skips the first
 * reflection; t1 == the reflected t0 skips the second. */
void tt_rmf_step_(const double x0[3], const double t0[3], const double u0[3], const double x1[3],
                  const double t1[3], double u1[3]);

/* out = R(a -> b) v, R the rotation about a x b by the angle between unit
 * vectors a and b (a ~ -b: 180 degrees about an axis perpendicular to a). */
void tt_rotate_min_(const double a[3], const double b[3], const double v[3], double out[3]);

/* Twist between two squares (nA, uA) -> (nB, uB): |R(nA -> nB) uA - uB|^2,
 * the squared chord of the rotation left after removing the minimal
 * rotation between the ring normals (exact for small angles). */
double tt_twist_chord2_(const double nA[3], const double uA[3], const double nB[3],
                        const double uB[3]);
/* The angle (degrees) of a squared chord between unit vectors. */
double tt_chord2_deg_(double chord2);

#endif
