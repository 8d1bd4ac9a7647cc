/* Every tree (issue 14 item 4): trees that do not connect are all found by
 * default (--max-trees 0), on the split phantom (two of the root's children
 * occluded) and on the shared carotid MRA (three vessels in its MIP). */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <string.h>

/* Components of t holding at least min_mm of centerline. */
static size_t trees_longer(const tt_tree *t, double min_mm)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    double len[64] = {0};
    size_t nc = 0, big = 0;
    for (size_t s = 0; s < tt_tree_segment_count(t); ++s) {
        size_t c = (size_t)sg[s].component;
        if (c >= 64)
            continue;
        nc = c + 1 > nc ? c + 1 : nc;
        for (uint32_t k = 1; k < sg[s].count; ++k) {
            const double *a = sc[sg[s].first + k - 1].c, *b = sc[sg[s].first + k].c;
            len[c] += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                           (a[2] - b[2]) * (a[2] - b[2]));
        }
    }
    for (size_t c = 0; c < nc; ++c)
        big += len[c] >= min_mm;
    return big;
}

/* The split phantom: the occluded subtrees are trees of their own, found
 * without a seed; --max-trees 1 keeps only one, and covers less of the truth. */
TEST(extract_split_phantom_every_tree)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    tt_phantom_options_kind(&o, TT_PHANTOM_SPLIT);
    tt_tree *truth = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &truth));
    CHECK_OK(ctx, tt_phantom_volume(ctx, &o, truth, &vol));
    double ov[2] = {0, 0};
    size_t trees[2] = {0, 0};
    for (int one = 0; one < 2; ++one) {
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        CHECK_EQ(eo.max_trees, (size_t)0); /* every tree is the default */
        if (one)
            eo.max_trees = 1;
        tt_tree *got = NULL;
        tt_extract_stats st;
        CHECK_OK(ctx, tt_extract(ctx, &vol, &eo, &got, &st));
        tt_compare_options co;
        tt_compare_options_default(&co);
        co.branch_min_radius_mm = 1.5 * o.spacing[0];
        tt_compare_result r;
        CHECK_OK(ctx, tt_tree_compare(ctx, got, truth, &co, &r));
        ov[one] = r.ov;
        trees[one] = trees_longer(got, 20.0);
        fprintf(stderr, "split phantom, max-trees %s: %zu trees (%zu of >= 20 mm), OV %.3f, "
                "branches %zu of %zu\n", one ? "1" : "default", st.trees, trees[one], r.ov,
                r.ref_branches_found, r.ref_branches);
        tt_tree_destroy(got);
    }
    CHECK_MSG(trees[0] >= 2, "%zu trees of >= 20 mm: the occluded subtree is lost", trees[0]);
    CHECK_EQ(trees[1], (size_t)1);
    CHECK_MSG(ov[0] >= ov[1] + 0.05, "OV %.3f with every tree, %.3f with one", ov[0], ov[1]);
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* The shared carotid MRA: its MIP shows three vertical vessels, the middle
 * one not connected to the others in the volume; all are trees. */
TEST(extract_carotid_mra_every_tree)
{
    const char *src = tt_test_shared("carotid-mra/carotid.mha");
    if (!src)
        SKIP("../shared/data/carotid-mra is absent");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_volume_read(ctx, src, NULL, &vol));
    tt_tree *got = NULL;
    tt_extract_stats st;
    CHECK_OK(ctx, tt_extract(ctx, &vol, NULL, &got, &st));
    size_t big = trees_longer(got, 20.0);
    fprintf(stderr, "carotid: %zu trees (%zu of >= 20 mm), %zu segments\n", st.trees, big,
            st.branches);
    CHECK_MSG(big >= 2, "%zu trees of >= 20 mm: the unconnected vessel is lost", big);
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}
