/* The written centerlines describe the written surface (issue 15):
 * centerlines.swc is the tree the surface is fitted to, so the surface's
 * vertices lie on its round-cone union — measured as report.json measures
 * the fit (tt_measure_fidelity, joint zone TT_JOINT_ZONE): tube p95 <= 2 %
 * and joint p95 <= 5 % of the radius, on the demo phantom's extracted tree
 * and on a random tree of the guarantee family (tests/prepare_fixture.h).  Against centerlines-prepared.swc (the tiled tree,
 * what centerlines.swc held before) the joints are far off. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../prepare_fixture.h"

#include <stdlib.h>
#include <string.h>

static int measure(const char *dir, const char *swc, tt_fidelity *f)
{
    tt_context *ctx = tt_context_create(NULL);
    char p[4096];
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tree *t = NULL;
    char space[16];
    snprintf(p, sizeof p, "%s/surface.vtp", dir);
    CHECK_MSG(tt_import_mesh(ctx, p, &m, space) == TT_OK, "%s", tt_context_message(ctx));
    snprintf(p, sizeof p, "%s/%s", dir, swc);
    CHECK_MSG(tt_swc_read(ctx, p, &t) == TT_OK, "%s", tt_context_message(ctx));
    CHECK_MSG(tt_measure_fidelity(ctx, &m, t, TT_JOINT_ZONE, f) == TT_OK, "%s",
              tt_context_message(ctx));
    tt_tree_destroy(t);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

static int check_dir(const char *what, const char *dir)
{
    tt_fidelity w, p;
    CHECK_EQ(measure(dir, "centerlines.swc", &w), 0);
    CHECK_EQ(measure(dir, "centerlines-prepared.swc", &p), 0);
    printf("%s: against centerlines.swc tube p95 %.2f %%, joint p95 %.2f %%; against "
           "centerlines-prepared.swc tube p95 %.2f %%, joint p95 %.2f %%\n", what,
           100 * w.tube_p95, 100 * w.joint_p95, 100 * p.tube_p95, 100 * p.joint_p95);
    CHECK(w.tube_vertices > 0 && w.joint_vertices > 0);
    CHECK_MSG(w.tube_p95 <= 0.02 && w.joint_p95 <= 0.05, "%s: tube p95 %.2f %%, joint p95 %.2f %%",
              what, 100 * w.tube_p95, 100 * w.joint_p95);
    return 0;
}

TEST(cli_written_centerlines_describe_the_surface)
{
    char args[8192];
    /* the demo: the phantom CT, extracted */
    snprintf(args, sizeof args, "demo -o %s -q", tt_test_tmp("demo"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK_EQ(check_dir("demo phantom", tt_test_tmp("demo/result")), 0);
    /* a random tree */
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL; /* the guarantee family's first tree (meets the preconditions) */
    for (uint64_t seed = 1; !t && seed < 100; seed++)
        t = guarantee_tree(ctx, seed);
    CHECK(t);
    CHECK(tt_swc_write(ctx, t, tt_test_tmp("random.swc"), NULL) == TT_OK);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    snprintf(args, sizeof args, "run %s -o %s -q", tt_test_tmp("random.swc"), tt_test_tmp("rnd"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK_EQ(check_dir("random tree", tt_test_tmp("rnd")), 0);
    /* TT_MEASURE_RUN=OUTDIR: also print the figures of an earlier run
     * (e.g. the chest CTA's), not checked */
    const char *extra = getenv("TT_MEASURE_RUN");
    if (extra && *extra) {
        tt_fidelity w, p;
        if (!measure(extra, "centerlines.swc", &w) && !measure(extra, "centerlines-prepared.swc", &p))
            printf("%s: against centerlines.swc tube p95 %.2f %%, joint p95 %.2f %%; against "
                   "centerlines-prepared.swc tube p95 %.2f %%, joint p95 %.2f %%\n", extra,
                   100 * w.tube_p95, 100 * w.joint_p95, 100 * p.tube_p95, 100 * p.joint_p95);
    }
    return 0;
}
