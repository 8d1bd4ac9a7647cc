/* bench_masks: segmentations in (issue 14 item 7).  Each mask of the chest
 * CTA (made by a segmentation model) and their aortic union as one label
 * image goes through `tubetree run` as a user's label image would; printed
 * per mask, against the targets of issue 14: Dice of the level-2 surface
 * with the mask, the share of the mask's medial axis inside the tree's
 * tubes, and the median error of centerlines.vtp's radii against the mask's
 * maximal inscribed radius (tests/segmentation_fixture.h); then the tree,
 * the round cones' Dice at each step and the time.
 *   bench_masks [SHARED_DATA_DIR [OUT_PREFIX]]   (skips when the data is absent) */
#include "../segmentation_fixture.h"

#include <time.h>

static double now(void)
{
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int run_mask(const char *path, const char *label, const char *outdir)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p = NULL;
    tt_job *job = NULL;
    tt_volume grid;
    tt_volume_init(&grid);
    uint8_t *mask = NULL;
    int rc = 1;
    if (!ctx || tt_params_create(ctx, &p) || tt_params_add_stages(ctx, p, NULL, NULL) ||
        tt_params_set(ctx, p, "label", label) || tt_params_set(ctx, p, "caps", "true") ||
        tt_job_create(ctx, &job) ||
        tt_volume_read(ctx, path, NULL, &grid) ||
        tt_volume_mask(ctx, &grid, TT_INPUT_LABELMAP, atoi(label), &mask, NULL))
        goto done;
    double t0 = now();
    if (tt_run(ctx, p, path, outdir, 1, job) != TT_OK)
        goto done;
    double secs = now() - t0;
    segmentation_score_ s;
    if (segmentation_score(ctx, &grid, mask, job, &s))
        goto done;
    char vtp[4200];
    double med = NAN, p90 = NAN;
    snprintf(vtp, sizeof vtp, "%s/centerlines.vtp", outdir);
    if (written_radius_error(ctx, &grid, mask, vtp, &med, &p90))
        goto done;
    printf("  %-34s Dice %.3f %s  axis %5.1f %% %s  radius error %4.1f %% %s (p90 %.1f %%)  | "
           "%zu segments, %zu trees, %zu axis voxels; cones Dice raw %.3f, fit target %.3f, "
           "prepared %.3f; tube radius vs inscribed at the raw centres %.1f %%; %.1f s\n",
           strrchr(path, '/') + 1, s.dice, s.dice >= 0.92 ? "ok " : "LOW", 100.0 * s.axis_covered,
           s.axis_covered >= 0.95 ? "ok " : "LOW", 100.0 * med, med <= 0.05 ? "ok " : "HIGH",
           100.0 * p90, s.segments, s.trees, s.axis_voxels, s.dice_raw, s.dice_target,
           s.dice_prepared, 100.0 * s.radius_error, secs);
    rc = 0;
done:
    if (rc && ctx)
        printf("  %s: %s\n", path, tt_context_message(ctx));
    tt_free(ctx, mask);
    tt_volume_free(&grid);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return rc;
}

int main(int argc, char **argv)
{
    static const char *const names[] = {"aorta", "brachiocephalic_trunk",
                                        "common_carotid_artery_left", "subclavian_artery_left",
                                        "celiac_trunk", "superior_mesenteric_artery"};
    const char *base = argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT;
    const char *prefix = argc > 2 ? argv[2] : "/tmp/bench_masks";
    char path[4096], out[4096];
    snprintf(path, sizeof path, "%s/chest-cta/masks/aorta.nii.gz", base);
    FILE *probe = fopen(path, "rb");
    if (!probe) {
        printf("bench_masks: skipped, %s is absent\n", path);
        return 0;
    }
    fclose(probe);
    printf("bench_masks: the chest CTA's masks as label images, tubetree run at level 2\n"
           "  targets: surface Dice >= 0.92 with the mask; medial axis (thinned mask) >= 95 %% "
           "inside the tree's tubes; radius error <= 5 %%: centerlines.vtp's "
           "MaximumInscribedSphereRadius against the mask's maximal inscribed radius (largest "
           "ball inside, centre within a voxel), median over the points\n");
    int rc = 0;
    for (size_t m = 0; m < sizeof names / sizeof names[0]; ++m) {
        snprintf(path, sizeof path, "%s/chest-cta/masks/%s.nii.gz", base, names[m]);
        snprintf(out, sizeof out, "%s-%s", prefix, names[m]);
        rc |= run_mask(path, "0", out);
    }
    /* the aorta and its three supra-aortic branches as one label image */
    tt_context *ctx = tt_context_create(NULL);
    tt_volume u, v;
    tt_volume_init(&u);
    tt_volume_init(&v);
    snprintf(path, sizeof path, "%s/chest-cta/masks/aorta.nii.gz", base);
    if (tt_volume_read(ctx, path, NULL, &u) == TT_OK) {
        size_t n = tt_volume_voxel_count(&u);
        for (size_t m = 1; m < 4; ++m) {
            snprintf(path, sizeof path, "%s/chest-cta/masks/%s.nii.gz", base, names[m]);
            if (tt_volume_read(ctx, path, NULL, &v) != TT_OK)
                break;
            for (size_t i = 0; i < n; ++i)
                if (v.data[i] > 0.5f && u.data[i] == 0.0f)
                    u.data[i] = (float)(m + 1);
            tt_volume_free(&v);
        }
        snprintf(path, sizeof path, "%s-union.nii.gz", prefix);
        if (tt_volume_write(ctx, &u, path) == TT_OK) {
            snprintf(out, sizeof out, "%s-union", prefix);
            rc |= run_mask(path, "0", out);
        }
    }
    tt_volume_free(&u);
    tt_context_destroy(ctx);
    return rc;
}
