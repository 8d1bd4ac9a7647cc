/* bench_chest: the chest CTA (aortic dissection) from CT to surface, and how
 * well the vessel model matches the masks (issues 3/5 follow-up: "the chest
 * surface looks like a lumpy blob").
 *   bench_chest [SHARED_DATA_DIR [OUT_PREFIX]]
 * (default ../shared/data beside the source; OUT_PREFIX default
 * /tmp/bench_chest: the runs are written to OUT_PREFIX-auto and
 * OUT_PREFIX-seeded, preview.png included).  Skips (exit 0) when the data
 * is absent.  Two cases: the automatic seed and the seed in the mid
 * ascending aorta (the extract tests' seed).  Per case:
 *  - the raw tree of extraction: segments, points, segments shorter than 2
 *    mean radii, short leaves (spurs: shorter than 2 radii of their joint),
 *    radius roughness |r_i - r_{i+1}| / mean r along segments (median,
 *    p95) and the per-segment max/min radius ratio (median, worst);
 *  - what preparation repaired (its facts);
 *  - agreement with the masks on their grid, for the raw tree's round
 *    cones (tt_ideal_distance < 0 = inside), the fit target's, the
 *    prepared tree's and the final level-2 surface (inside = odd number of
 *    crossings of a ray along the grid's third axis): Dice and share of
 *    mask voxels covered, against the union of the aorta and its three
 *    supra-aortic masks, and the coverage of each mask;
 *  - the diameters on the raw tree's aortic path at the report's
 *    landmarks, against aorta_report.json's total diameter (as the test
 *    extract_chest_cta_aorta measures them).
 * Environment: BENCH_CHEST_CASE=auto|seeded (one case only). */
#include "../chest_fixture.h"
#include "../inside_fixture.h"
#include "tubetree/pipeline.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NMASK 6
static const char *const mask_file[NMASK] = {"aorta", "brachiocephalic_trunk",
                                             "common_carotid_artery_left",
                                             "subclavian_artery_left", "celiac_trunk",
                                             "superior_mesenteric_artery"};

static double now(void)
{
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The tree's quality (tests/chest_fixture.h). */
static void print_quality(tt_context *ctx, const char *what, const tt_tree *t)
{
    tree_quality_ q;
    if (tree_quality(ctx, t, &q))
        return;
    printf("  %s tree: %zu segments, %zu sections, %.0f mm; %zu segments shorter than 2 mean "
           "radii; %zu of %zu leaves shorter than 2 joint radii (spurs); radius roughness "
           "|dr|/r median %.3f p95 %.3f; max/min radius in a segment median %.2f worst %.2f; "
           "%zu slab pairs of branches touching away from a joint\n",
           what, q.segments, q.sections, q.length_mm, q.short_segments, q.spurs, q.leaves,
           q.rough_median, q.rough_p95, q.ratio_median, q.ratio_max, q.touching);
}

typedef struct truth_ {
    tt_volume mask[NMASK];
    uint8_t *any;  /* union of the aorta and the supra-aortic masks (0..3) */
    size_t n, any_count, count[NMASK];
} truth_;

/* Agreement of an inside labelling (in[] on the mask grid) with the truth. */
static void agreement(const char *what, const truth_ *tr, const uint8_t *in)
{
    size_t both = 0, model = 0, hit[NMASK] = {0};
    for (size_t i = 0; i < tr->n; ++i) {
        model += in[i];
        both += in[i] && tr->any[i];
        for (int m = 0; m < NMASK; ++m)
            hit[m] += in[i] && tr->mask[m].data[i] > 0.5f;
    }
    printf("    %-22s Dice %.3f, covers %.1f %% of the arch masks, %.1f %% of the model inside "
           "them; covers", what, 2.0 * (double)both / (double)(model + tr->any_count),
           100.0 * (double)both / (double)tr->any_count,
           model ? 100.0 * (double)both / (double)model : 0.0);
    for (int m = 0; m < NMASK; ++m)
        printf(" %s %.0f %%", mask_file[m],
               tr->count[m] ? 100.0 * (double)hit[m] / (double)tr->count[m] : 0.0);
    printf("\n");
}

/* The diameters on the raw tree's aortic path at the report's landmarks. */
static void diameters(const tt_tree *t)
{
    size_t path_seg[4096], npath = aortic_path(t, path_seg, 4096);
    double dist[10], diam[10], worst = 0;
    landmark_diameters(t, path_seg, npath, dist, diam);
    printf("  aortic diameters on the raw tree's aortic path vs aorta_report.json (total):");
    for (int l = 1; l <= 7; ++l) {
        double err = (diam[l] - lm[l][3]) / lm[l][3];
        printf(" %s %.1f/%.0f (%+.0f %%%s)", lm_name[l], diam[l], lm[l][3], 100.0 * err,
               dist[l] < 6.0 ? "" : ", path far");
        if (dist[l] < 6.0)
            worst = fmax(worst, fabs(err));
    }
    printf("; worst |error| %.0f %%\n", 100.0 * worst);
}

static void prepare_facts(const tt_job *job)
{
    printf("  prepare:");
    for (size_t i = 0; i < tt_job_fact_count(job); ++i) {
        const char *stage, *key, *text;
        double value;
        tt_job_fact_get(job, i, &stage, &key, &value, &text);
        if (!text && strcmp(stage, "prepare") == 0 && value != 0 &&
            strstr(key, "seconds") == NULL)
            printf(" %s %g", key, value);
    }
    printf("\n");
}

static int run_case(const char *ct, const char *outdir, const double *seed, truth_ *tr)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p = NULL;
    tt_job *job = NULL;
    int rc = 1;
    uint8_t *in = malloc(tr->n);
    if (!ctx || !in || tt_params_create(ctx, &p) || tt_params_add_stages(ctx, p, NULL, NULL) ||
        tt_params_set(ctx, p, "caps", "true") || tt_job_create(ctx, &job))
        goto done;
    if (seed) {
        char s[128];
        snprintf(s, sizeof s, "%g,%g,%g", seed[0], seed[1], seed[2]);
        if (tt_params_set(ctx, p, "seed", s))
            goto done;
    }
    double t0 = now();
    if (tt_run(ctx, p, ct, outdir, 1, job) != TT_OK) {
        fprintf(stderr, "bench_chest: %s\n", tt_context_message(ctx));
        goto done;
    }
    printf("%s seed: tubetree run -> %s in %.1f s\n", seed ? "given" : "automatic", outdir,
           now() - t0);
    const tt_tree *raw = tt_job_raw_tree(job), *prep = tt_job_tree(job),
                  *fit = tt_job_fit_tree(job);
    const tt_mesh *surf = tt_job_final_mesh(job);
    print_quality(ctx, "raw", raw);
    print_quality(ctx, "prepared", prep);
    prepare_facts(job);
    diameters(raw);
    printf("  agreement with the masks (%zu voxels in the aorta + supra-aortic masks):\n",
           tr->any_count);
    const tt_volume *grid = &tr->mask[0];
    if (cones_inside(ctx, grid, raw, in) == 0)
        agreement("raw tree cones", tr, in);
    if (cones_inside(ctx, grid, fit, in) == 0)
        agreement("fit target cones", tr, in);
    if (cones_inside(ctx, grid, prep, in) == 0)
        agreement("prepared tree cones", tr, in);
    if (surf && surface_inside(ctx, grid, surf, in) == 0)
        agreement("level-2 surface", tr, in);
    rc = 0;
done:
    if (rc && ctx)
        fprintf(stderr, "bench_chest: %s\n", tt_context_message(ctx));
    free(in);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return rc;
}

int main(int argc, char **argv)
{
    const char *base = argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT;
    const char *prefix = argc > 2 ? argv[2] : "/tmp/bench_chest";
    const char *only = getenv("BENCH_CHEST_CASE");
    char ct[4096], path[4096];
    snprintf(ct, sizeof ct, "%s/chest-cta/ct.nii.gz", base);
    FILE *probe = fopen(ct, "rb");
    if (!probe) {
        printf("bench_chest: skipped, %s is absent\n", ct);
        return 0;
    }
    fclose(probe);
    tt_context *ctx = tt_context_create(NULL);
    truth_ tr;
    memset(&tr, 0, sizeof tr);
    for (int m = 0; m < NMASK; ++m) {
        tt_volume_init(&tr.mask[m]);
        snprintf(path, sizeof path, "%s/chest-cta/masks/%s.nii.gz", base, mask_file[m]);
        if (tt_volume_read(ctx, path, NULL, &tr.mask[m]) != TT_OK) {
            fprintf(stderr, "bench_chest: %s\n", tt_context_message(ctx));
            return 1;
        }
    }
    tr.n = tt_volume_voxel_count(&tr.mask[0]);
    tr.any = calloc(tr.n, 1);
    if (!tr.any)
        return 1;
    for (size_t i = 0; i < tr.n; ++i) {
        for (int m = 0; m < NMASK; ++m) {
            int on = tr.mask[m].data[i] > 0.5f;
            tr.count[m] += on;
            if (m < 4 && on)
                tr.any[i] = 1;
        }
        tr.any_count += tr.any[i];
    }
    int rc = 0;
    if (!only || strcmp(only, "auto") == 0) {
        snprintf(path, sizeof path, "%s-auto", prefix);
        rc |= run_case(ct, path, NULL, &tr);
    }
    if (!only || strcmp(only, "seeded") == 0) {
        snprintf(path, sizeof path, "%s-seeded", prefix);
        rc |= run_case(ct, path, lm[3], &tr);
    }
    for (int m = 0; m < NMASK; ++m)
        tt_volume_free(&tr.mask[m]);
    free(tr.any);
    tt_context_destroy(ctx);
    return rc;
}
