/* Private to mesher/: the exact round-cone distance behind tt_ideal. */
#ifndef TT_IDEAL_INTERNAL_H
#define TT_IDEAL_INTERNAL_H

/* Signed distance from p to the round cone (sphere (a, ra) swept linearly
 * to (b, rb)), negative inside. */
double tt_round_cone_distance_(const double a[3], double ra, const double b[3], double rb,
                               const double p[3]);

#endif
