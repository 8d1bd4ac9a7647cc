/* The intensity model (issue 14): what a study is (CT or MR), the band
 * learnt from it, refusals of studies without contrast and of seeds outside
 * a vessel — on the phantom's kinds (known truth) and on the shared studies. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <stdlib.h>
#include <string.h>

static int message_has(tt_context *ctx, const char *s)
{
    const char *m = tt_context_message(ctx);
    if (!strstr(m, s)) {
        fprintf(stderr, "message without '%s': %s\n", s, m);
        return 0;
    }
    return 1;
}

static tt_status phantom(tt_context *ctx, const tt_phantom_options *o, tt_tree **truth,
                         tt_volume *vol)
{
    tt_volume_init(vol);
    tt_status st = tt_phantom_tree(ctx, o, truth);
    return st ? st : tt_phantom_volume(ctx, o, *truth, vol);
}

/* An MR angiogram (arbitrary units, no air, a bias field, bright fat) is
 * found, from its root and automatically, with the CT phantom's accuracy
 * (radii within 10 % of the truth: each section's own half maximum).
 * With its DICOM modality it is MR; without one (a NIfTI) its values only
 * say it is not HU: unknown units, the same data-driven band; --modality mr
 * overrides. */
TEST(extract_mr_phantom_found)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    tt_phantom_options_kind(&o, TT_PHANTOM_MR);
    tt_tree *truth = NULL;
    tt_volume vol;
    CHECK_OK(ctx, phantom(ctx, &o, &truth, &vol));
    size_t n = tt_volume_voxel_count(&vol), neg = 0;
    float lo = vol.data[0], hi = vol.data[0];
    for (size_t i = 0; i < n; ++i) {
        neg += vol.data[i] < 0;
        lo = fminf(lo, vol.data[i]);
        hi = fmaxf(hi, vol.data[i]);
    }
    CHECK_EQ(neg, (size_t)0);
    CHECK(!strcmp(vol.meta->modality, "MR"));
    tt_volume_meta *meta = vol.meta;
    /* 2: the DICOM modality MR, root seed; 1: no modality (a NIfTI), root
     * seed; 0: no modality, automatic, --modality mr */
    for (int run = 2; run >= 0; --run) {
        int seeded = run > 0;
        vol.meta = run == 2 ? meta : NULL;
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        eo.has_seed = seeded;
        if (run == 0)
            eo.modality = TT_MODALITY_MR;
        memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
        tt_tree *got = NULL;
        tt_extract_stats st;
        CHECK_OK(ctx, tt_extract(ctx, &vol, &eo, &got, &st));
        tt_compare_options co;
        tt_compare_options_default(&co);
        co.branch_min_radius_mm = 1.5 * o.spacing[0];
        tt_compare_result r;
        CHECK_OK(ctx, tt_tree_compare(ctx, got, truth, &co, &r));
        fprintf(stderr, "MR phantom (%s, values %.0f..%.0f): %s; band %.0f..%g, vessel %.0f, "
                "surroundings %.0f; OV %.3f, radius error median %.3f, branches %zu of %zu\n",
                seeded ? "root seed" : "automatic", lo, hi, st.modality_why, st.low_hu,
                st.high_hu, st.vessel_value, st.tissue_value, r.ov, r.radius_error_median,
                r.ref_branches_found, r.ref_branches);
        CHECK_EQ(st.modality, run == 1 ? TT_MODALITY_UNKNOWN : TT_MODALITY_MR);
        if (run == 1)
            CHECK(strstr(st.modality_why, "not HU") != NULL);
        CHECK_MSG(r.ov >= 0.95, "OV %.3f < 0.95", r.ov);
        CHECK_MSG(r.ref_branches_found == r.ref_branches, "found %zu of %zu branches",
                  r.ref_branches_found, r.ref_branches);
        /* each section's own half maximum (radii.c): 5 %; one global level
         * under the bias field gave 19.5 % */
        CHECK_MSG(r.radius_error_median <= 0.10, "radius error median %.3f > 0.10",
                  r.radius_error_median);
        tt_tree_destroy(got);
    }
    vol.meta = meta;
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* A CT without contrast (vessels 40 HU in tissue 55, bone 1000): refused
 * with TT_ERR_NOT_FOUND and no tree, the message saying so; a band given
 * by hand still forces a run. */
TEST(extract_plain_ct_phantom_refused)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    tt_phantom_options_kind(&o, TT_PHANTOM_CT_PLAIN);
    tt_tree *truth = NULL, *got = NULL;
    tt_volume vol;
    CHECK_OK(ctx, phantom(ctx, &o, &truth, &vol));
    CHECK_EQ(tt_extract(ctx, &vol, NULL, &got, NULL), TT_ERR_NOT_FOUND);
    CHECK(got == NULL);
    CHECK(message_has(ctx, "no arterial contrast"));
    CHECK(message_has(ctx, "HU"));
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.lumen_low_hu = 600; /* forced: the bone distractor, as asked */
    eo.lumen_high_hu = 2000;
    tt_status st = tt_extract(ctx, &vol, &eo, &got, NULL);
    CHECK_MSG(st != TT_ERR_NOT_FOUND || !strstr(tt_context_message(ctx), "no arterial contrast"),
              "a given band was refused as without contrast: %s", tt_context_message(ctx));
    tt_tree_destroy(got);
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* Seeds in soft tissue or air (CT) and in tissue (MR) are refused, quoting
 * the value there; a seed in the lumen is taken (MR: not "0 HU there"). */
TEST(extract_seed_outside_a_vessel_refused)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.bone = 0;
    tt_tree *truth = NULL, *got = NULL;
    tt_volume vol;
    CHECK_OK(ctx, phantom(ctx, &o, &truth, &vol));
    /* air in one corner, as outside a body */
    for (size_t z = 0; z < 20; ++z)
        for (size_t y = 0; y < 20; ++y)
            for (size_t x = 0; x < 20; ++x)
                TT_VOXEL(&vol, x, y, z) = -1000.0f;
    double corner[3], tissue[3], ijk[3] = {5, 5, 5}, ijt[3] = {0, 0, 0};
    tt_volume_index_to_lps(&vol, ijk, corner);
    /* soft tissue: a voxel far from every vessel (the ball's edge) */
    ijt[0] = (double)vol.dim[0] - 6;
    ijt[1] = (double)vol.dim[1] - 6;
    ijt[2] = 0.5 * (double)vol.dim[2];
    tt_volume_index_to_lps(&vol, ijt, tissue);
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.has_seed = 1;
    memcpy(eo.seed, corner, sizeof eo.seed);
    CHECK_EQ(tt_extract(ctx, &vol, &eo, &got, NULL), TT_ERR_NOT_FOUND);
    CHECK(got == NULL);
    CHECK(message_has(ctx, "reads -1000 HU") && message_has(ctx, "air"));
    memcpy(eo.seed, tissue, sizeof eo.seed);
    CHECK_EQ(tt_extract(ctx, &vol, &eo, &got, NULL), TT_ERR_NOT_FOUND);
    CHECK(message_has(ctx, "soft tissue"));
    CHECK(message_has(ctx, "reads 6") || message_has(ctx, "reads 5")); /* ~60 HU */
    tt_tree_destroy(truth);
    tt_volume_free(&vol);

    tt_phantom_options_kind(&o, TT_PHANTOM_MR);
    CHECK_OK(ctx, phantom(ctx, &o, &truth, &vol));
    memcpy(eo.seed, tissue, sizeof eo.seed);
    CHECK_EQ(tt_extract(ctx, &vol, &eo, &got, NULL), TT_ERR_NOT_FOUND);
    CHECK(message_has(ctx, "below this study's bright-vessel population"));
    memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
    tt_extract_stats st;
    CHECK_OK(ctx, tt_extract(ctx, &vol, &eo, &got, &st));
    CHECK(st.vessel_value > 600); /* the lumen's own value, in the volume's units */
    tt_tree_destroy(got);
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* The shared non-contrast abdominal CT (aorta 30-60 HU): refused, no tree. */
TEST(extract_noncontrast_ct_refused)
{
    const char *src = tt_test_shared("ct-jpeg2000");
    if (!src)
        SKIP("../shared/data/ct-jpeg2000 is absent");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_volume_read(ctx, src, NULL, &vol));
    tt_tree *got = NULL;
    tt_extract_stats st;
    memset(&st, 0, sizeof st);
    CHECK_EQ(tt_extract(ctx, &vol, NULL, &got, &st), TT_ERR_NOT_FOUND);
    CHECK(got == NULL);
    fprintf(stderr, "ct-jpeg2000: %s\n", tt_context_message(ctx));
    CHECK(message_has(ctx, "no arterial contrast"));
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* The shared phase-contrast MRA (an MHA: no modality, values 0-580): not
 * HU, nothing says MR: unknown units, the data-driven band. */
TEST(extract_carotid_mra_unknown_units)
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
    fprintf(stderr, "carotid: %s; band %.0f..%g, vessel %.0f, surroundings %.0f, %zu segments, "
            "lumen %zu voxels\n", st.modality_why, st.low_hu, st.high_hu, st.vessel_value,
            st.tissue_value, st.branches, st.lumen_voxels);
    CHECK_EQ(st.modality, TT_MODALITY_UNKNOWN);
    CHECK_MSG(st.branches >= 3, "%zu segments: not a bifurcation", st.branches);
    CHECK_MSG((double)st.lumen_voxels < 0.1 * (double)tt_volume_voxel_count(&vol),
              "the lumen is %zu of %zu voxels: leaked", st.lumen_voxels,
              tt_volume_voxel_count(&vol));
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}
