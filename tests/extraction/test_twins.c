/* Twins agree (issue 14 item 6): the same voxels with geometry that differs
 * by a few ppm (a DICOM series' slice step from rounded positions, a NIfTI's
 * float pixdim) give the same tree.  bench_twins prints the same comparison
 * for more cases. */
#include "chest_fixture.h"
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <math.h>
#include <string.h>

/* Trees of a and b (extracted with eo) agree: overlap both ways, segment
 * count; *ov_out: the smaller overlap. */
static int same_tree(tt_context *ctx, const char *what, const tt_volume *a, const tt_volume *b,
                     const tt_extract_options *eo, double *ov_out)
{
    tt_tree *ta = NULL, *tb = NULL;
    CHECK_OK(ctx, tt_extract(ctx, a, eo, &ta, NULL));
    CHECK_OK(ctx, tt_extract(ctx, b, eo, &tb, NULL));
    tt_compare_result ab, ba;
    CHECK_OK(ctx, tt_tree_compare(ctx, tb, ta, NULL, &ab));
    CHECK_OK(ctx, tt_tree_compare(ctx, ta, tb, NULL, &ba));
    fprintf(stderr, "%s (%s seed): OV %.4f / %.4f, AI %.4f mm, %zu / %zu segments\n", what,
            eo->has_seed ? "given" : "automatic", ab.ov, ba.ov, ab.ai_mm,
            tt_tree_segment_count(ta), tt_tree_segment_count(tb));
    *ov_out = fmin(ab.ov, ba.ov);
    CHECK_MSG(ab.ov >= 0.99 && ba.ov >= 0.99, "%s: OV %.4f / %.4f < 0.99", what, ab.ov, ba.ov);
    CHECK_MSG(tt_tree_segment_count(ta) == tt_tree_segment_count(tb), "%s: %zu vs %zu segments",
              what, tt_tree_segment_count(ta), tt_tree_segment_count(tb));
    tt_tree_destroy(ta);
    tt_tree_destroy(tb);
    return 0;
}

/* A phantom on a 1 mm grid (a spacing that is a short binary fraction, as
 * 0.5, 0.75, 1.25 and 1.5 mm are: distances in mm tie exactly there) and its
 * copies with the slice step 2 ppm longer, every spacing 3 ppm longer and
 * the origin 3 um away: the same tree from the same seed and without one.
 * Before the distances were computed in voxel units, the working spacings
 * within 10 ppm made equal and the rays' steps counted, the slice step +2 ppm
 * gave the chest CTA 37 segments instead of 24 (OV 0.93). */
TEST(extract_geometry_ppm_gives_the_same_tree)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options po;
    tt_phantom_options_default(&po);
    po.seed = 3;
    po.dim[0] = po.dim[1] = 120;
    po.dim[2] = 96;
    po.spacing[0] = po.spacing[1] = po.spacing[2] = 1.0;
    tt_tree *truth = NULL;
    tt_volume ref;
    tt_volume_init(&ref);
    CHECK_OK(ctx, tt_phantom_tree(ctx, &po, &truth));
    CHECK_OK(ctx, tt_phantom_volume(ctx, &po, truth, &ref));
    const struct {
        const char *name;
        double scale[3], shift_um[3];
        int automatic;
    } twin[] = {
        {"slice step +2 ppm", {1, 1, 1 + 2e-6}, {0, 0, 0}, 1},
        {"slice step -2 ppm", {1, 1, 1 - 2e-6}, {0, 0, 0}, 0},
        {"every spacing +3 ppm", {1 + 3e-6, 1 + 3e-6, 1 + 3e-6}, {0, 0, 0}, 1},
        {"origin +3 um", {1, 1, 1}, {3, -3, 3}, 0},
    };
    double worst = 1;
    for (size_t i = 0; i < sizeof twin / sizeof twin[0]; ++i) {
        tt_volume v;
        tt_volume_init(&v);
        CHECK_OK(ctx, tt_volume_copy(ctx, &ref, &v));
        for (int a = 0; a < 3; ++a) {
            v.spacing[a] *= twin[i].scale[a];
            v.origin[a] += 1e-3 * twin[i].shift_um[a];
        }
        for (int automatic = 0; automatic <= twin[i].automatic; ++automatic) {
            tt_extract_options eo;
            tt_extract_options_default(&eo);
            eo.has_seed = !automatic;
            memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
            double ov;
            if (same_tree(ctx, twin[i].name, &ref, &v, &eo, &ov))
                return 1;
            worst = fmin(worst, ov);
        }
        tt_volume_free(&v);
    }
    fprintf(stderr, "phantom twins: worst OV %.4f\n", worst);
    tt_tree_destroy(truth);
    tt_volume_free(&ref);
    tt_context_destroy(ctx);
    return 0;
}

/* The chest CTA as NIfTI and as its DICOM twin (../shared/data), from the
 * automatic seed (extract_chest_cta_dicom_equals_nifti has the given one),
 * and the NIfTI with its slice step 2 ppm longer: the same tree. */
TEST(extract_chest_cta_twins_agree)
{
    const char *p = tt_test_shared("chest-cta/ct.nii.gz");
    if (!p)
        SKIP("../shared/data/chest-cta is absent");
    char nii[4096];
    snprintf(nii, sizeof nii, "%s", p);
    p = tt_test_shared("chest-cta/dicom");
    if (!p)
        SKIP("../shared/data/chest-cta/dicom is absent");
    char dcm[4096];
    snprintf(dcm, sizeof dcm, "%s", p);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume a, b;
    tt_volume_init(&a);
    tt_volume_init(&b);
    CHECK_OK(ctx, tt_volume_read(ctx, nii, NULL, &a));
    CHECK_OK(ctx, tt_volume_read(ctx, dcm, NULL, &b));
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    double ov;
    if (same_tree(ctx, "chest CTA NIfTI vs DICOM", &a, &b, &eo, &ov))
        return 1;
    tt_volume_free(&b);
    tt_volume_init(&b);
    CHECK_OK(ctx, tt_volume_copy(ctx, &a, &b));
    b.spacing[2] *= 1 + 2e-6;
    eo.has_seed = 1;
    memcpy(eo.seed, lm[3], sizeof eo.seed); /* mid ascending aorta */
    if (same_tree(ctx, "chest CTA, slice step +2 ppm", &a, &b, &eo, &ov))
        return 1;
    tt_volume_free(&a);
    tt_volume_free(&b);
    tt_context_destroy(ctx);
    return 0;
}
