/* Up-vectors (paper §2.3.4): double-reflection rotation-minimising frames,
 * the minimal rotation, the twist measure.  See frames.h (the per-slab steps
 * are inline there). */
#include "frames.h"

#include <stddef.h>

void tt_perpendicular_(const double n[3], double u[3])
{
    double ax = fabs(n[0]), ay = fabs(n[1]), az = fabs(n[2]);
    double e[3] = {0, 0, 0};
    if (ax <= ay && ax <= az)
        e[0] = 1;
    else if (ay <= az)
        e[1] = 1;
    else
        e[2] = 1;
    v3_cross(n, e, u);
    if (!v3_normalize_if(u, 1e-300)) { /* n not unit or zero: any axis */
        u[0] = 1, u[1] = 0, u[2] = 0;
    }
}

void tt_rmf_step_(const double x0[3], const double t0[3], const double u0[3], const double x1[3],
                  const double t1[3], double u1[3])
{
    double v1[3];
    v3_sub(x1, x0, v1);
    if (!v3_normalize_if(v1, 1e-300))
        v1[0] = v1[1] = v1[2] = 0; /* x1 == x0: no first reflection */
    tt_rmf_step_unit_(v1, t0, u0, t1, u1);
}

double tt_chord2_deg_(double chord2)
{
    double h = sqrt(chord2) / 2;
    if (h > 1)
        h = 1;
    return 2.0 * asin(h) * (180.0 / 3.14159265358979323846);
}
