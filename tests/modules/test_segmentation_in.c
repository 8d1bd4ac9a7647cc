/* Segmentations in (issue 14 item 7): a label image or a level set given to
 * `tubetree run` becomes centerlines on the mask's medial axis and a tube-tree
 * surface that covers the mask. */
#include "segmentation_fixture.h"
#include "tt_test.h"

#include <stdio.h>
#include <string.h>

/* A Y: trunk r 4 mm along +z from z = -20 to 0, two children r 2.5 mm to
 * (+-14, 0, 18); round cones on a 0.5 mm grid.  Label 1 is the Y, label 2 a
 * straight tube r 2 mm beside it (x = 20). */
static int make_y(tt_context *ctx, tt_volume *vol, int level_set)
{
    static const double xyz[] = {0, 0, -20, 0, 0, -10, 0, 0, 0, -7, 0, 9, -14, 0, 18,
                                 7, 0, 9, 14, 0, 18};
    static const double rad[] = {4, 4, 4, 2.5, 2.5, 2.5, 2.5};
    static const int64_t par[] = {-1, 0, 1, 2, 3, 2, 5};
    static const double side_xyz[] = {22, 0, -20, 22, 0, 15};
    static const double side_r[] = {2, 2};
    static const int64_t side_par[] = {-1, 0};
    tt_tree *y = NULL, *side = NULL;
    size_t dim[3] = {100, 30, 100};
    double origin[3] = {-22, -7.5, -24}, spacing[3] = {0.5, 0.5, 0.5};
    if (tt_tree_from_points(ctx, 7, xyz, rad, par, NULL, &y) ||
        tt_tree_from_points(ctx, 2, side_xyz, side_r, side_par, NULL, &side) ||
        tt_volume_alloc(ctx, vol, dim, origin, spacing, NULL))
        return 1;
    size_t n = tt_volume_voxel_count(vol);
    uint8_t *in = malloc(n);
    int rc = !in || cones_inside(ctx, vol, y, in);
    for (size_t i = 0; !rc && i < n; ++i)
        vol->data[i] = in[i] ? 1.0f : 0.0f;
    rc = rc || cones_inside(ctx, vol, side, in);
    for (size_t i = 0; !rc && i < n; ++i)
        if (in[i])
            vol->data[i] = 2.0f;
    if (level_set && !rc) { /* negative inside the Y, by its union's signed distance */
        tt_ideal *ideal = NULL;
        rc = tt_ideal_create(ctx, y, &ideal) != TT_OK;
        for (size_t i = 0; !rc && i < n; ++i) {
            double ijk[3] = {(double)(i % dim[0]), (double)(i / dim[0] % dim[1]),
                             (double)(i / (dim[0] * dim[1]))}, p[3];
            tt_volume_index_to_lps(vol, ijk, p);
            vol->data[i] = (float)tt_ideal_distance(ideal, p, NULL);
        }
        tt_ideal_destroy(ideal);
    }
    free(in);
    tt_tree_destroy(y);
    tt_tree_destroy(side);
    return rc;
}

static const char *fact_text(const tt_job *job, const char *want)
{
    for (size_t i = 0; i < tt_job_fact_count(job); ++i) {
        const char *stage, *key, *text;
        double v;
        tt_job_fact_get(job, i, &stage, &key, &v, &text);
        if (strcmp(key, want) == 0)
            return text;
    }
    return NULL;
}

/* Run the pipeline on `path` with params name=value pairs; the job stays. */
static int run_on(tt_context *ctx, const char *path, const char *outdir, const char *const *kv,
                  tt_params **p, tt_job **job)
{
    if (tt_params_create(ctx, p) || tt_params_add_stages(ctx, *p, NULL, NULL) ||
        tt_params_set(ctx, *p, "caps", "true") || tt_job_create(ctx, job))
        return -1;
    for (; kv && kv[0]; kv += 2)
        if (tt_params_set(ctx, *p, kv[0], kv[1]))
            return -1;
    return (int)tt_run(ctx, *p, path, outdir, 0, *job);
}

/* Median |r - truth| / truth over the raw tree's sections away from the
 * joint and the ends (truth: 4 mm on the trunk below z = -3, 2.5 mm on the
 * children beyond 4 mm from the joint). */
static double y_radius_error(const tt_tree *t)
{
    const tt_section *s = tt_tree_sections(t);
    size_t n = tt_tree_section_count(t), m = 0;
    double *e = malloc((n + 1) * sizeof *e);
    for (size_t k = 0; e && k < n; ++k) {
        const double *c = s[k].c;
        double truth = 0;
        if (c[2] < -3 && c[2] > -17 && fabs(c[0]) < 1)
            truth = 4.0;
        else if (c[2] > 4 && c[2] < 15 && fabs(c[0]) > 2)
            truth = 2.5;
        if (truth > 0)
            e[m++] = fabs(s[k].r - truth) / truth;
    }
    qsort(e, m, sizeof *e, inside_cmp_double_);
    double med = m ? e[m / 2] : INFINITY;
    free(e);
    return med;
}

TEST(segmentation_label_image_becomes_a_tree_and_surface)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK(ctx && make_y(ctx, &vol, 0) == 0);
    const char *path = tt_test_tmp("y-labels.nii.gz");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, path));
    double labels[4];
    size_t count = 0;
    CHECK_EQ(tt_volume_guess_kind(&vol, labels, 4, &count), TT_INPUT_LABELMAP);
    CHECK(count == 2 && labels[0] == 1.0 && labels[1] == 2.0);
    tt_params *p = NULL;
    tt_job *job = NULL;
    static const char *const kv[] = {"label", "1", NULL};
    CHECK_OK(ctx, run_on(ctx, path, tt_test_tmp("out"), kv, &p, &job));
    const char *kind = fact_text(job, "input_kind");
    CHECK_MSG(kind && strcmp(kind, "labelmap") == 0, "input_kind %s", kind ? kind : "(none)");
    const tt_tree *raw = tt_job_raw_tree(job);
    CHECK_EQ(tt_tree_segment_count(raw), 3);
    CHECK_EQ(tt_tree_component_count(raw), 1); /* label 2 is not taken */
    double err = y_radius_error(raw);
    uint8_t *mask = NULL;
    CHECK_OK(ctx, tt_volume_mask(ctx, &vol, TT_INPUT_LABELMAP, 1, &mask, NULL));
    segmentation_score_ s;
    CHECK(segmentation_score(ctx, &vol, mask, job, &s) == 0);
    fprintf(stderr, "Y label image: radius error %.1f %%, surface Dice %.3f, medial axis %.1f %%\n",
            100 * err, s.dice, 100 * s.axis_covered);
    CHECK_MSG(err <= 0.05, "radius error %.1f %%", 100 * err);
    CHECK_MSG(s.dice >= 0.92, "surface Dice %.3f", s.dice);
    CHECK_MSG(s.axis_covered >= 0.95, "medial axis covered %.1f %%", 100 * s.axis_covered);
    tt_free(ctx, mask);
    tt_job_destroy(job);
    tt_params_destroy(p);
    /* label 0: every label, both trees */
    static const char *const all[] = {"label", "0", NULL};
    CHECK_OK(ctx, run_on(ctx, path, tt_test_tmp("out-all"), all, &p, &job));
    CHECK_EQ(tt_tree_component_count(tt_job_raw_tree(job)), 2);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

TEST(segmentation_missing_label_is_refused)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK(ctx && make_y(ctx, &vol, 0) == 0);
    const char *path = tt_test_tmp("y-labels.nii.gz");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, path));
    char args[4096];
    snprintf(args, sizeof args, "run %s -o %s --label 7 -q", path, tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), TT_ERR_NOT_FOUND);
    CHECK(tt_test_stderr_has("no voxel has label 7 (labels present: 1, 2)"));
    CHECK(tt_test_stderr_has("y-labels.nii.gz"));
    CHECK(!tt_test_file_exists(tt_test_tmp("out")));
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

TEST(segmentation_level_set_is_read_inside_negative)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK(ctx && make_y(ctx, &vol, 1) == 0);
    const char *path = tt_test_tmp("y-levelset.nii.gz");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, path));
    CHECK_EQ(tt_volume_guess_kind(&vol, NULL, 0, NULL), TT_INPUT_IMAGE); /* never guessed */
    tt_params *p = NULL;
    tt_job *job = NULL;
    static const char *const kv[] = {"input-kind", "levelset", NULL};
    CHECK_OK(ctx, run_on(ctx, path, tt_test_tmp("out"), kv, &p, &job));
    const tt_tree *raw = tt_job_raw_tree(job);
    CHECK_EQ(tt_tree_segment_count(raw), 3);
    uint8_t *mask = NULL;
    CHECK_OK(ctx, tt_volume_mask(ctx, &vol, TT_INPUT_LEVELSET, 0, &mask, NULL));
    segmentation_score_ s;
    CHECK(segmentation_score(ctx, &vol, mask, job, &s) == 0);
    double err = y_radius_error(raw);
    fprintf(stderr, "Y level set: radius error %.1f %%, surface Dice %.3f\n", 100 * err, s.dice);
    CHECK_MSG(err <= 0.05, "radius error %.1f %%", 100 * err);
    CHECK_MSG(s.dice >= 0.92, "surface Dice %.3f", s.dice);
    tt_free(ctx, mask);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* An elliptic tube (semi-axes 4 and 2 mm along x and y, 30 mm along z, label
 * 1) on a 0.5 mm grid: not round, so its two radii differ. */
static int make_ellipse(tt_context *ctx, tt_volume *vol)
{
    size_t dim[3] = {24, 16, 70};
    double origin[3] = {-5.75, -3.75, -17.25}, spacing[3] = {0.5, 0.5, 0.5};
    if (tt_volume_alloc(ctx, vol, dim, origin, spacing, NULL))
        return 1;
    for (size_t i = 0; i < tt_volume_voxel_count(vol); ++i) {
        double ijk[3] = {(double)(i % dim[0]), (double)(i / dim[0] % dim[1]),
                         (double)(i / (dim[0] * dim[1]))}, p[3];
        tt_volume_index_to_lps(vol, ijk, p);
        vol->data[i] = p[0] * p[0] / 16 + p[1] * p[1] / 4 <= 1 && fabs(p[2]) <= 15 ? 1.0f : 0.0f;
    }
    return 0;
}

/* Median radius of the tree's points in the middle of the tube (|z| < 8). */
static double mid_radius(const tt_tree *t)
{
    const tt_section *s = tt_tree_sections(t);
    size_t n = tt_tree_section_count(t), m = 0;
    double *r = malloc((n + 1) * sizeof *r), med = NAN;
    for (size_t k = 0; r && k < n; ++k)
        if (fabs(s[k].c[2]) < 8)
            r[m++] = s[k].r;
    if (m) {
        qsort(r, m, sizeof *r, inside_cmp_double_);
        med = r[m / 2];
    }
    free(r);
    return med;
}

/* The two radii of a mask: centerlines.vtp's MaximumInscribedSphereRadius is
 * the largest ball inside (2 mm, the short semi-axis), the surface follows
 * the mask's wall (an ellipse, not the round tube of the SWC radius). */
TEST(segmentation_inscribed_radius_and_surface_on_the_wall)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK(ctx && make_ellipse(ctx, &vol) == 0);
    const char *path = tt_test_tmp("ellipse.nii.gz");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, path));
    uint8_t *mask = NULL;
    CHECK_OK(ctx, tt_volume_mask(ctx, &vol, TT_INPUT_LABELMAP, 0, &mask, NULL));
    double dice[2] = {0, 0};
    for (int round = 0; round < 2; ++round) {
        static const char *const wall[] = {"mask-wall", "true", NULL};
        static const char *const no_wall[] = {"mask-wall", "false", NULL};
        char out[4096], vtp[4200];
        snprintf(out, sizeof out, "%s", tt_test_tmp(round ? "ellipse-round" : "ellipse-wall"));
        tt_params *p = NULL;
        tt_job *job = NULL;
        CHECK_OK(ctx, run_on(ctx, path, out, round ? no_wall : wall, &p, &job));
        segmentation_score_ s;
        CHECK(segmentation_score(ctx, &vol, mask, job, &s) == 0);
        dice[round] = s.dice;
        snprintf(vtp, sizeof vtp, "%s/centerlines.vtp", out);
        tt_tree *written = NULL;
        CHECK_OK(ctx, tt_vmtk_read(ctx, vtp, NULL, 0.5, &written));
        double inscribed = mid_radius(written), tube = mid_radius(tt_job_fit_tree(job));
        fprintf(stderr, "ellipse 4 x 2 mm (%s): MaximumInscribedSphereRadius %.3f mm, tube radius "
                "%.3f mm, surface Dice %.3f\n", round ? "round tubes" : "on the wall", inscribed,
                tube, s.dice);
        CHECK_MSG(fabs(inscribed - 2.0) <= 0.1, "inscribed radius %.3f mm, not 2", inscribed);
        CHECK_MSG(tube > 2.4, "tube radius %.3f mm", tube);
        tt_tree_destroy(written);
        tt_job_destroy(job);
        tt_params_destroy(p);
    }
    CHECK_MSG(dice[0] >= 0.95, "surface on the wall: Dice %.3f", dice[0]);
    CHECK_MSG(dice[0] > dice[1] + 0.05, "the wall (Dice %.3f) is no better than round tubes (%.3f)",
              dice[0], dice[1]);
    tt_free(ctx, mask);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* A Slicer segmentation file (.seg.nrrd: a label volume with Segment<N>_*
 * header fields) is a label image like any other. */
TEST(segmentation_slicer_seg_nrrd_is_read)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK(ctx && make_y(ctx, &vol, 0) == 0);
    const char *plain = tt_test_tmp("y.nrrd");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, plain));
    /* the header fields Slicer writes, inserted before the blank line */
    FILE *in = fopen(plain, "rb");
    CHECK(in != NULL);
    fseek(in, 0, SEEK_END);
    long size = ftell(in);
    fseek(in, 0, SEEK_SET);
    char *buf = malloc((size_t)size + 1);
    CHECK(buf && fread(buf, 1, (size_t)size, in) == (size_t)size);
    fclose(in);
    buf[size] = 0;
    char *blank = strstr(buf, "\n\n");
    CHECK(blank != NULL);
    static const char fields[] =
        "\nSegment0_ID:=Segment_1\nSegment0_Name:=vessel\nSegment0_LabelValue:=1\n"
        "Segment0_Layer:=0\nSegment0_Color:=0.9 0.3 0.3\nSegment1_ID:=Segment_2\n"
        "Segment1_Name:=other\nSegment1_LabelValue:=2\nSegment1_Layer:=0\n"
        "Segmentation_MasterRepresentation:=Binary labelmap\n"
        "Segmentation_ContainedRepresentationNames:=Binary labelmap|";
    const char *path = tt_test_tmp("y.seg.nrrd");
    FILE *o = fopen(path, "wb");
    CHECK(o != NULL);
    fwrite(buf, 1, (size_t)(blank - buf), o);
    fputs(fields, o);
    fwrite(blank, 1, (size_t)(size - (blank - buf)), o);
    fclose(o);
    free(buf);
    tt_params *p = NULL;
    tt_job *job = NULL;
    static const char *const kv[] = {"label", "1", NULL};
    CHECK_OK(ctx, run_on(ctx, path, tt_test_tmp("out-seg"), kv, &p, &job));
    const char *kind = fact_text(job, "input_kind");
    CHECK_MSG(kind && strcmp(kind, "labelmap") == 0, "input_kind %s", kind ? kind : "(none)");
    CHECK_EQ(tt_tree_segment_count(tt_job_raw_tree(job)), 3);
    CHECK_EQ(tt_tree_component_count(tt_job_raw_tree(job)), 1);
    CHECK_MSG(y_radius_error(tt_job_raw_tree(job)) <= 0.05, "radius error %.1f %%",
              100 * y_radius_error(tt_job_raw_tree(job)));
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* A real segmentation (the chest CTA's aorta mask, made by a segmentation
 * model): one tree, the medial axis inside its tubes, the surface close to
 * the mask (bench_masks prints every mask). */
TEST(segmentation_chest_aorta_mask)
{
    const char *path = tt_test_shared("chest-cta/masks/aorta.nii.gz");
    if (!path)
        SKIP("../shared/data/chest-cta is absent");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_volume_read(ctx, path, NULL, &vol));
    tt_params *p = NULL;
    tt_job *job = NULL;
    CHECK_OK(ctx, run_on(ctx, path, tt_test_tmp("out"), NULL, &p, &job));
    uint8_t *mask = NULL;
    CHECK_OK(ctx, tt_volume_mask(ctx, &vol, TT_INPUT_LABELMAP, 0, &mask, NULL));
    segmentation_score_ s;
    CHECK(segmentation_score(ctx, &vol, mask, job, &s) == 0);
    fprintf(stderr, "chest aorta mask: %zu segments, surface Dice %.3f, medial axis %.1f %%\n",
            s.segments, s.dice, 100 * s.axis_covered);
    CHECK_EQ(s.trees, 1);
    CHECK_MSG(s.axis_covered >= 0.95, "medial axis covered %.1f %%", 100 * s.axis_covered);
    CHECK_MSG(s.dice >= 0.92, "surface Dice %.3f", s.dice);
    char vtp[4200];
    double med = NAN, p90 = NAN;
    snprintf(vtp, sizeof vtp, "%s/centerlines.vtp", tt_test_tmp("out"));
    CHECK(written_radius_error(ctx, &vol, mask, vtp, &med, &p90) == 0);
    fprintf(stderr, "chest aorta mask: MaximumInscribedSphereRadius error %.1f %% (p90 %.1f %%)\n",
            100 * med, 100 * p90);
    CHECK_MSG(med <= 0.05, "radius error %.1f %%", 100 * med);
    tt_free(ctx, mask);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}
