/* strict_trees: writes the generated trees of the strict self-intersection
 * sample and benchmark as SWC files (tests/cgal/cgal_sample.sh).
 *
 *   strict_trees DIR FIRST COUNT
 *   strict_trees DIR example      (the embedded example tree: DIR/example.swc)
 *
 * Tree i (FIRST <= i < FIRST + COUNT) is DIR/tree-i.swc, by i % 4:
 *   0  a random tree of the guarantee family (tests/prepare_fixture.h: 60
 *      slabs, 2-6 children, branch angles up to 150 deg, 25 deg of bend per
 *      slab, radius jumps on odd seeds), not filtered by the preconditions;
 *   1  a random tree of 120 slabs, tight bends (35 deg per slab), children
 *      beside their siblings more often, radii 0.3-5 mm, radius jumps;
 *   2  a sharp n-furcation (tests/joint_fixture.h jittered_star): 2-6
 *      children at 60-150 deg, child radius 0.3-1.0 x the parent's;
 *   3  a main vessel with 1-4 side branches at 60-150 deg (main_and_side).
 * The numbers depend only on i. */
#include "tubetree/mesher.h"
#include "../prepare_fixture.h"
#include "../joint_fixture.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double unit(uint64_t *x) /* [0, 1) */
{
    *x = *x * 6364136223846793005u + 1442695040888963407u;
    return (double)(*x >> 11) / 9007199254740992.0;
}

static tt_tree *make(tt_context *ctx, uint64_t i)
{
    uint64_t x = i * 0x9E3779B97F4A7C15u + 7;
    unit(&x);
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = i + 1;
    ro.max_children = 6;
    ro.max_branch_angle_deg = 150;
    tt_tree *t = NULL, *j;
    switch (i % 4) {
    case 0:
    case 1:
        ro.target_slabs = i % 4 ? 120 : 60;
        ro.curvature_deg = i % 4 ? 35 : 25;
        if (i % 4) {
            ro.same_quadrant_probability = 0.3;
            ro.min_radius = 0.3;
            ro.max_radius = 5;
        }
        if (tt_tree_random(ctx, &ro, &t))
            return NULL;
        if (i % 4 || (i / 4) % 2) {
            j = with_radius_jumps(ctx, t);
            tt_tree_destroy(t);
            t = j;
        }
        return t;
    case 2: {
        int nk = 2 + (int)(unit(&x) * 5);
        double a = 60 + 90 * unit(&x), rp = 1 + 3 * unit(&x), rc = rp * (0.3 + 0.7 * unit(&x));
        return jittered_star(ctx, a, nk, rp, rc, i + 1);
    }
    default: {
        int ns = 1 + (int)(unit(&x) * 4);
        double a = 60 + 90 * unit(&x), rp = 1 + 3 * unit(&x), rc = rp * (0.3 + 0.7 * unit(&x));
        return main_and_side(ctx, a, ns, rp, rc);
    }
    }
}

int main(int argc, char **argv)
{
    if (argc != 4 && !(argc == 3 && !strcmp(argv[2], "example"))) {
        fprintf(stderr, "usage: strict_trees DIR FIRST COUNT | strict_trees DIR example\n");
        return 1;
    }
    tt_context *ctx = tt_context_create(NULL);
    if (!ctx)
        return 1;
    int rc = 0;
    if (argc == 3) {
        char path[4096];
        tt_tree *t = NULL;
        snprintf(path, sizeof path, "%s/example.swc", argv[1]);
        if (tt_tree_example(ctx, &t) || tt_swc_write(ctx, t, path, "the example tree")) {
            fprintf(stderr, "strict_trees: example: %s\n", tt_context_message(ctx));
            rc = 1;
        }
        tt_tree_destroy(t);
        tt_context_destroy(ctx);
        return rc;
    }
    uint64_t first = strtoull(argv[2], NULL, 10), n = strtoull(argv[3], NULL, 10);
    for (uint64_t i = first; i < first + n && !rc; i++) {
        tt_tree *t = make(ctx, i);
        char path[4096];
        snprintf(path, sizeof path, "%s/tree-%llu.swc", argv[1], (unsigned long long)i);
        if (!t || tt_swc_write(ctx, t, path, "strict_trees sample")) {
            fprintf(stderr, "strict_trees: tree %llu: %s\n", (unsigned long long)i, tt_context_message(ctx));
            rc = 1;
        }
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return rc;
}
