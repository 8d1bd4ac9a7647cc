/* Up-vectors (paper §2.3.4): double-reflection rotation-minimising frames,
 * the minimal rotation, the twist measure.  See frames.h (the steps are
 * inline there; here what is not hot). */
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

double tt_chord2_deg_(double chord2)
{
    double h = sqrt(chord2) / 2;
    if (h > 1)
        h = 1;
    return 2.0 * asin(h) * (180.0 / 3.14159265358979323846);
}
