/* bench_stars: n-furcations ("stars", tests/joint_fixture.h) through
 * preparation, symmetric and jittered (each child's angle +- 5 deg, azimuth
 * +- 10 deg, radius +- 10 %, seeded per case).
 *
 *   bench_stars [NK [JITTER]]   (default: 2..6 children, symmetric and jittered)
 *
 * Parent radius 2, children 0.4-0.9 of it at 20-80 degrees (step 2), only
 * joints that meet the preconditions (tt_prepare_precondition_violations).
 * Per family: joints that lost a child when prepared for level 2 (verifying
 * the plain level-2 surface, tt_prepare_for_surface) or for level 0, joints
 * with intersecting face pairs left after that, the widenings it took, and
 * how many are dirty without verification (level 0 / level 2 surfaces). */
#include "tubetree/mesher.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../joint_fixture.h"

#include <stdio.h>
#include <stdlib.h>

static size_t pairs_of(tt_context *ctx, const tt_tree *p, int level)
{
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = level;
    so.fit = TT_FIT_NONE;
    tt_mesh m;
    tt_mesh_init(&m);
    size_t n = 0;
    if (tt_prepare_subdivided_surface(ctx, p, &so, &m) ||
        tt_mesh_self_intersections_(ctx, &m, &n))
        n = SIZE_MAX;
    tt_mesh_free(&m);
    return n;
}

static void family(tt_context *ctx, int nk, int jitter)
{
    size_t cases = 0, lost = 0, dirty = 0, widened = 0, raw0 = 0, raw2 = 0, failed = 0;
    for (int a = 20; a <= 80; a += 2)
        for (int f = 4; f <= 9; f++) {
            double rc = 0.2 * f; /* 0.4 .. 0.9 of the parent's radius 2 */
            uint64_t seed = jitter ? (uint64_t)(a * 100 + f * 10 + nk) : 0;
            tt_tree *t = jittered_star(ctx, a, nk, 2, rc, seed), *p2 = NULL, *p0 = NULL, *u = NULL;
            if (!t || tt_prepare_precondition_violations(ctx, t, 1.25, 4.0) != 0) {
                tt_tree_destroy(t);
                continue;
            }
            tt_subdivide_options so;
            tt_subdivide_options_default(&so);
            so.level = 2;
            tt_prepare_options raw;
            tt_prepare_options_default(&raw);
            raw.verify_rounds = 0;
            tt_prepare_stats s2, s0, su;
            if (tt_prepare_for_surface(ctx, t, NULL, &so, &p2, NULL, &s2) ||
                tt_prepare(ctx, t, NULL, &p0, &s0) || tt_prepare(ctx, t, &raw, &u, &su)) {
                failed++;
            } else {
                size_t want = (size_t)nk + 1;
                cases++;
                lost += tt_tree_segment_count(p2) != want || tt_tree_segment_count(p0) != want;
                dirty += pairs_of(ctx, p2, 2) > 0 || pairs_of(ctx, p0, 0) > 0;
                widened += s2.joints_widened + s0.joints_widened;
                raw0 += pairs_of(ctx, u, 0) > 0;
                raw2 += pairs_of(ctx, u, 2) > 0;
            }
            tt_tree_destroy(t);
            tt_tree_destroy(p2);
            tt_tree_destroy(p0);
            tt_tree_destroy(u);
            tt_clear_warnings(ctx);
        }
    printf("%d children, %-9s: %3zu joints, %3zu lost a child, %zu dirty after verification, "
           "%4zu widenings; without verification dirty at L0 %3zu, L2 %3zu%s\n",
           nk, jitter ? "jittered" : "symmetric", cases, lost, dirty, widened, raw0, raw2,
           failed ? " (some preparations failed)" : "");
}

int main(int argc, char **argv)
{
    tt_context *ctx = tt_context_create(NULL);
    if (!ctx)
        return 1;
    if (argc > 1) {
        family(ctx, atoi(argv[1]), argc > 2 && atoi(argv[2]) != 0);
    } else {
        for (int nk = 2; nk <= 6; nk++)
            for (int j = 0; j <= 1; j++)
                family(ctx, nk, j);
    }
    tt_context_destroy(ctx);
    return 0;
}
