/* Up-vectors (paper §2.3.4): double-reflection rotation-minimising frames,
 * the minimal rotation, the twist measure.  See frames.h. */
#include "frames.h"

#include "vec3.h"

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

/* Make u unit and perpendicular to unit t (Gram-Schmidt); falls back to a
 * deterministic perpendicular if u is (numerically) parallel to t. */
static void orthonormalize(const double t[3], double u[3])
{
    v3_axpy(-v3_dot(u, t), t, u);
    if (!v3_normalize_if(u, 1e-24))
        tt_perpendicular_(t, u);
}

void tt_rmf_step_(const double x0[3], const double t0[3], const double u0[3], const double x1[3],
                  const double t1[3], double u1[3])
{
    double v1[3], rL[3], tL[3];
    v3_sub(x1, x0, v1);
    v3_copy(u0, rL);
    v3_copy(t0, tL);
    double c1 = v3_norm2(v1);
    if (c1 > 1e-300) {
        double k = 2.0 / c1;
        v3_axpy(-k * v3_dot(v1, u0), v1, rL);
        v3_axpy(-k * v3_dot(v1, t0), v1, tL);
    }
    double v2[3];
    v3_sub(t1, tL, v2);
    double c2 = v3_norm2(v2);
    if (c2 > 1e-300)
        v3_axpy(-2.0 / c2 * v3_dot(v2, rL), v2, rL);
    v3_copy(rL, u1);
    orthonormalize(t1, u1);
}

void tt_rotate_min_(const double a[3], const double b[3], const double v[3], double out[3])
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

double tt_twist_chord2_(const double nA[3], const double uA[3], const double nB[3],
                        const double uB[3])
{
    double r[3], d[3];
    tt_rotate_min_(nA, nB, uA, r);
    v3_sub(r, uB, d);
    return v3_norm2(d);
}

double tt_chord2_deg_(double chord2)
{
    double h = sqrt(chord2) / 2;
    if (h > 1)
        h = 1;
    return 2.0 * asin(h) * (180.0 / 3.14159265358979323846);
}
