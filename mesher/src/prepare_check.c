/* tt_prepare_precondition_violations: the checkable precondition of the
 * clean-surface guarantee (mesher.h): branches stay apart away from their
 * joints.  A branch is a maximal chain of segments (single-child joints
 * joined, as tt_prepare joins them).  Slabs of two different branches must be
 * farther apart, axis to axis, than clearance x (ra + rb) (r the larger end
 * radius of each slab), unless both lie within `zone` joint radii of a joint
 * the two branches share — their common joint, or a joint of each closer
 * than 2 (r + r') to the other (preparation merges or widens those): there
 * preparation decides.  Branches that meet no common joint (cousins, far
 * branches) must stay apart everywhere.
 * Slab pairs of one branch are not checked (a branch that bends back into
 * itself is a precondition the checker does not see).  Cost: all slab pairs
 * whose boxes meet, O(S^2) in the worst case; meant for tests and for
 * diagnosing an input, not for the pipeline. */
#include "tree_internal.h"
#include "vec3.h"

#include <math.h>

/* Distance between the segments p1-q1 and p2-q2 (closest points, clamped). */
static double seg_seg(const double p1[3], const double q1[3], const double p2[3], const double q2[3])
{
    double d1[3], d2[3], r[3];
    v3_sub(q1, p1, d1);
    v3_sub(q2, p2, d2);
    v3_sub(p1, p2, r);
    double a = v3_dot(d1, d1), e = v3_dot(d2, d2), f = v3_dot(d2, r);
    double s = 0, t = 0;
    if (a < 1e-300 && e < 1e-300) {
        s = t = 0;
    } else if (a < 1e-300) {
        t = fmin(1, fmax(0, f / e));
    } else {
        double c = v3_dot(d1, r);
        if (e < 1e-300) {
            s = fmin(1, fmax(0, -c / a));
        } else {
            double b = v3_dot(d1, d2), den = a * e - b * b;
            s = den > 1e-300 ? fmin(1, fmax(0, (b * f - c * e) / den)) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = fmin(1, fmax(0, -c / a));
            } else if (t > 1) {
                t = 1;
                s = fmin(1, fmax(0, (b - c) / a));
            }
        }
    }
    double x[3];
    for (int k = 0; k < 3; k++)
        x[k] = p1[k] + d1[k] * s - p2[k] - d2[k] * t;
    return sqrt(v3_norm2(x));
}

static double point_seg(const double p[3], const double a[3], const double b[3])
{
    return seg_seg(a, b, p, p);
}

/* The joints of branch b (its start, if it has a parent, and its end, if it
 * branches): up to 2 in J. */
static int branch_joints(const tt_segment *g, const tt_section *q, const uint32_t *nc,
                         const int32_t *last, int32_t b, const tt_section **J)
{
    int n = 0;
    if (g[b].parent >= 0)
        J[n++] = &q[g[b].first];
    int32_t e = last[b];
    if (nc[e] >= 2)
        J[n++] = &q[g[e].first + g[e].count - 1];
    return n;
}

/* Both slabs near a joint of their branches that is the same joint, or two
 * joints close enough to count as one (within 2 (r + r') of each other,
 * which preparation merges or widens). */
static int in_joint_zone(const tt_section *Ja[2], int na, const tt_section *Jb[2], int nb,
                         const tt_section *A, const tt_section *B, const tt_section *C,
                         const tt_section *D, double zone)
{
    for (int i = 0; i < na; i++)
        for (int j = 0; j < nb; j++) {
            double d[3];
            v3_sub(Ja[i]->c, Jb[j]->c, d);
            if (sqrt(v3_norm2(d)) > 2.0 * (Ja[i]->r + Jb[j]->r))
                continue;
            double z = zone * fmax(Ja[i]->r, Jb[j]->r);
            double da = fmin(point_seg(Ja[i]->c, A->c, B->c), point_seg(Jb[j]->c, A->c, B->c));
            double db = fmin(point_seg(Ja[i]->c, C->c, D->c), point_seg(Jb[j]->c, C->c, D->c));
            if (da < z && db < z)
                return 1;
        }
    return 0;
}

size_t tt_prepare_precondition_violations(tt_context *ctx, const tt_tree *t, double clearance,
                                          double zone)
{
    size_t n = tt_tree_segment_count(t);
    const tt_segment *g = tt_tree_segments(t);
    const tt_section *q = tt_tree_sections(t);
    uint32_t *nc = tt_calloc(ctx, n ? n : 1, sizeof *nc);
    int32_t *br = tt_calloc(ctx, n ? n : 1, sizeof *br);
    int32_t *last = tt_calloc(ctx, n ? n : 1, sizeof *last);
    size_t bad = 0;
    if (!nc || !br || !last) {
        bad = SIZE_MAX;
        goto done;
    }
    for (size_t a = 0; a < n; a++)
        if (g[a].parent >= 0)
            nc[g[a].parent]++;
    for (size_t a = 0; a < n; a++) { /* parents come first */
        br[a] = g[a].parent >= 0 && nc[g[a].parent] == 1 ? br[g[a].parent] : (int32_t)a;
        if (nc[a] != 1)
            last[br[a]] = (int32_t)a;
    }
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + 1; b < n; b++) {
            if (br[a] == br[b])
                continue;
            const tt_section *Ja[2], *Jb[2];
            int na = branch_joints(g, q, nc, last, br[a], Ja);
            int nb = branch_joints(g, q, nc, last, br[b], Jb);
            for (uint32_t i = 0; i + 1 < g[a].count; i++) {
                const tt_section *A = &q[g[a].first + i], *B = A + 1;
                double ra = fmax(A->r, B->r);
                for (uint32_t j = 0; j + 1 < g[b].count; j++) {
                    const tt_section *C = &q[g[b].first + j], *D = C + 1;
                    double lim = clearance * (ra + fmax(C->r, D->r)), far = 0;
                    for (int k = 0; k < 3; k++) { /* boxes apart: no pair */
                        double lo1 = fmin(A->c[k], B->c[k]), hi1 = fmax(A->c[k], B->c[k]);
                        double lo2 = fmin(C->c[k], D->c[k]), hi2 = fmax(C->c[k], D->c[k]);
                        far = fmax(far, fmax(lo2 - hi1, lo1 - hi2));
                    }
                    if (far >= lim || seg_seg(A->c, B->c, C->c, D->c) >= lim)
                        continue;
                    bad += !in_joint_zone(Ja, na, Jb, nb, A, B, C, D, zone);
                }
            }
        }
done:
    tt_free(ctx, nc);
    tt_free(ctx, br);
    tt_free(ctx, last);
    return bad;
}
