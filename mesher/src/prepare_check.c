/* tt_prepare_precondition_violations: the checkable precondition of the
 * clean-surface guarantee (mesher.h): branches stay apart away from their
 * joints.  A branch is a maximal chain of segments (single-child joints
 * joined, as tt_prepare joins them).  Slabs of two different branches must be
 * farther apart, axis to axis, than clearance x (ra + rb) (r the larger end
 * radius of each slab), unless both lie within `zone` joint radii of one
 * branching joint (a node with >= 2 children: there preparation decides).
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

size_t tt_prepare_precondition_violations(tt_context *ctx, const tt_tree *t, double clearance,
                                          double zone)
{
    size_t n = tt_tree_segment_count(t);
    const tt_segment *g = tt_tree_segments(t);
    const tt_section *q = tt_tree_sections(t);
    uint32_t *nc = tt_calloc(ctx, n ? n : 1, sizeof *nc);
    int32_t *br = tt_calloc(ctx, n ? n : 1, sizeof *br);
    size_t bad = 0;
    if (!nc || !br) {
        bad = SIZE_MAX;
        goto done;
    }
    for (size_t a = 0; a < n; a++)
        if (g[a].parent >= 0)
            nc[g[a].parent]++;
    for (size_t a = 0; a < n; a++) /* parents come first */
        br[a] = g[a].parent >= 0 && nc[g[a].parent] == 1 ? br[g[a].parent] : (int32_t)a;
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + 1; b < n; b++) {
            if (br[a] == br[b])
                continue;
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
                    int exempt = 0;
                    for (size_t k = 0; k < n && !exempt; k++) {
                        if (nc[k] < 2)
                            continue;
                        const tt_section *J = &q[g[k].first + g[k].count - 1];
                        double z = zone * J->r;
                        exempt = point_seg(J->c, A->c, B->c) < z && point_seg(J->c, C->c, D->c) < z;
                    }
                    bad += !exempt;
                }
            }
        }
done:
    tt_free(ctx, nc);
    tt_free(ctx, br);
    return bad;
}
