/* Vessel extraction (tt_extract) against phantoms with known truth, and on
 * the real chest CTA when ../shared/data is there. */
#include "chest_fixture.h"
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <stdlib.h>
#include <string.h>

typedef struct run_ {
    tt_compare_result cmp;
    tt_extract_stats stats;
    double voxel_mm;
    size_t segments;
} run_;

/* Extract the phantom of options o from the seed at its root; compare with
 * branches of radius >= 1.5 voxels counted. */
static int run_phantom(tt_context *ctx, const tt_phantom_options *o, int seeded, run_ *r)
{
    tt_tree *truth = NULL, *got = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    if (tt_phantom_tree(ctx, o, &truth) || tt_phantom_volume(ctx, o, truth, &vol))
        return 1;
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    if (seeded) {
        eo.has_seed = 1;
        memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
    }
    tt_status st = tt_extract(ctx, &vol, &eo, &got, &r->stats);
    if (st != TT_OK) {
        fprintf(stderr, "tt_extract: %s\n", tt_context_message(ctx));
        return 1;
    }
    r->voxel_mm = fmin(o->spacing[0], fmin(o->spacing[1], o->spacing[2]));
    tt_compare_options co;
    tt_compare_options_default(&co);
    co.branch_min_radius_mm = 1.5 * r->voxel_mm;
    if (tt_tree_compare(ctx, got, truth, &co, &r->cmp))
        return 1;
    r->segments = tt_tree_segment_count(got);
    fprintf(stderr,
            "phantom %zux%zux%zu @ %.2f/%.2f/%.2f: OV %.3f OF %.3f OT %.3f AI %.3f mm "
            "(%.2f voxel) radius err median %.3f mean %+.3f; ref branches %zu found %zu; "
            "ext branches %zu spurious %zu; lumen %zu skeleton %zu spurs %zu cycles %zu; "
            "HU %.0f..%.0f; %.2f s; ref %zu tpr %zu fn %zu ext %zu tpm %zu fp %zu; "
            "outer-wall sections %zu\n",
            o->dim[0], o->dim[1], o->dim[2], o->spacing[0], o->spacing[1], o->spacing[2],
            r->cmp.ov, r->cmp.of, r->cmp.ot, r->cmp.ai_mm, r->cmp.ai_mm / r->voxel_mm,
            r->cmp.radius_error_median, r->cmp.radius_error_mean, r->cmp.ref_branches,
            r->cmp.ref_branches_found, r->cmp.ext_branches, r->cmp.ext_branches_spurious,
            r->stats.lumen_voxels, r->stats.skeleton_voxels, r->stats.spurs_pruned,
            r->stats.cycles_broken, r->stats.low_hu, r->stats.high_hu, r->stats.seconds_total,
            r->cmp.ref_points, r->cmp.tpr, r->cmp.fn, r->cmp.ext_points, r->cmp.tpm, r->cmp.fp,
            r->stats.outer_wall_sections);
    tt_tree_destroy(truth);
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    return 0;
}

/* The accuracy targets. */
static int meets_targets(const run_ *r)
{
    CHECK_MSG(r->cmp.ov >= 0.95, "OV %.3f < 0.95", r->cmp.ov);
    CHECK_MSG(r->cmp.ai_mm <= 0.5 * r->voxel_mm, "AI %.3f mm > half a voxel", r->cmp.ai_mm);
    CHECK_MSG(r->cmp.radius_error_median <= 0.10, "median radius error %.3f > 10%%",
              r->cmp.radius_error_median);
    CHECK_MSG(r->cmp.ref_branches_found == r->cmp.ref_branches,
              "found %zu of %zu branches of radius >= 1.5 voxels", r->cmp.ref_branches_found,
              r->cmp.ref_branches);
    CHECK_MSG(r->cmp.ext_branches_spurious * 10 <= r->cmp.ref_branches,
              "%zu spurious branches for %zu true ones", r->cmp.ext_branches_spurious,
              r->cmp.ref_branches);
    return 0;
}

TEST(extract_phantom_axial)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    run_ r;
    CHECK(run_phantom(ctx, &o, 1, &r) == 0);
    CHECK(meets_targets(&r) == 0);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_phantom_oblique)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.seed = 3;
    tt_phantom_oblique_direction(20.0, -15.0, 30.0, o.direction);
    run_ r;
    CHECK(run_phantom(ctx, &o, 1, &r) == 0);
    CHECK(meets_targets(&r) == 0);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_phantom_anisotropic)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.seed = 5;
    o.spacing[0] = o.spacing[1] = 0.7;
    o.spacing[2] = 1.2;
    o.dim[2] = 88;
    run_ r;
    CHECK(run_phantom(ctx, &o, 1, &r) == 0);
    CHECK(meets_targets(&r) == 0);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_phantom_automatic_seed)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.seed = 9;
    run_ r;
    CHECK(run_phantom(ctx, &o, 0, &r) == 0);
    /* Without a seed the root is the widest end found, so OF is not
     * comparable; overlap, distance and radii must still hold, and at most
     * one branch of radius >= 1.5 voxels may be missed (seen: 40 of 41). */
    CHECK_MSG(r.cmp.ov >= 0.95, "OV %.3f", r.cmp.ov);
    CHECK(r.cmp.ai_mm <= 0.5 * r.voxel_mm);
    CHECK(r.cmp.radius_error_median <= 0.10);
    CHECK(r.cmp.ref_branches_found + 1 >= r.cmp.ref_branches);
    CHECK(r.cmp.ext_branches_spurious * 10 <= r.cmp.ref_branches);
    tt_context_destroy(ctx);
    return 0;
}

TEST(mask_centerlines_of_a_phantom_lumen)
{
    /* A lumen mask from elsewhere (here: the noiseless phantom thresholded
     * half-way) gives the same tree through tt_mask_centerlines. */
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.noise_sigma = 0;
    o.bone = 0;
    tt_tree *truth = NULL, *got = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &truth));
    CHECK_OK(ctx, tt_phantom_volume(ctx, &o, truth, &vol));
    size_t n = tt_volume_voxel_count(&vol);
    uint8_t *mask = malloc(n);
    for (size_t i = 0; i < n; ++i)
        mask[i] = vol.data[i] > 0.5 * (o.vessel_hu + o.tissue_hu);
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.has_seed = 1;
    memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
    tt_extract_stats st;
    CHECK_OK(ctx, tt_mask_centerlines(ctx, &vol, mask, &eo, &got, &st));
    tt_compare_options co;
    tt_compare_options_default(&co);
    co.branch_min_radius_mm = 1.5 * o.spacing[0];
    tt_compare_result r;
    CHECK_OK(ctx, tt_tree_compare(ctx, got, truth, &co, &r));
    fprintf(stderr, "mask: OV %.3f AI %.3f radius err %.3f (%+.3f) found %zu/%zu spurious %zu\n",
            r.ov, r.ai_mm, r.radius_error_median, r.radius_error_mean, r.ref_branches_found,
            r.ref_branches, r.ext_branches_spurious);
    CHECK(r.ov >= 0.90);
    CHECK(r.ai_mm <= 0.5 * o.spacing[0]);
    CHECK(r.radius_error_median <= 0.15);
    CHECK(r.ref_branches_found == r.ref_branches);
    /* the root is at the seed */
    const tt_section *s0 = tt_tree_sections(got);
    double d = sqrt((s0->c[0] - eo.seed[0]) * (s0->c[0] - eo.seed[0]) +
                    (s0->c[1] - eo.seed[1]) * (s0->c[1] - eo.seed[1]) +
                    (s0->c[2] - eo.seed[2]) * (s0->c[2] - eo.seed[2]));
    CHECK_MSG(d < 2.0 * tt_tree_sections(truth)[0].r, "root %.1f mm from the seed", d);
    free(mask);
    tt_tree_destroy(truth);
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* A vessel that runs through a neck into a chamber (a valve, a partial-
 * volume contact): tube r 4 mm, neck r 1.5 mm, ball r 12 mm.  The branch
 * into the ball is wider than 1.6 x the neck and than the tube: it is cut,
 * and only that cut keeps the centerline out of the ball. */
static size_t sections_in_ball(tt_context *ctx, const tt_volume *vol, double widening)
{
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.modality = TT_MODALITY_CT; /* HU without air or fat: not recognisable from the values */
    eo.has_seed = 1;
    eo.seed[0] = 20;
    eo.seed[1] = 20;
    eo.seed[2] = 20;
    eo.widening_factor = widening;
    tt_tree *t = NULL;
    if (tt_extract(ctx, vol, &eo, &t, NULL) != TT_OK)
        return SIZE_MAX;
    size_t in = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); ++i)
        in += tt_tree_sections(t)[i].c[0] > 62.0;
    tt_tree_destroy(t);
    return in;
}

TEST(extract_cut_at_a_neck)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    size_t dim[3] = {90, 40, 40};
    double sp[3] = {1, 1, 1};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &vol, dim, NULL, sp, NULL));
    for (size_t k = 0; k < dim[2]; ++k)
        for (size_t j = 0; j < dim[1]; ++j)
            for (size_t i = 0; i < dim[0]; ++i) {
                double x = (double)i, r = hypot((double)j - 20.0, (double)k - 20.0);
                double d = x < 2 ? -1.0 : x < 50 ? 4.0 - r : x < 60 ? 1.5 - r : -1.0;
                double ball = 12.0 - sqrt((x - 72) * (x - 72) + r * r);
                d = fmax(d, ball); /* > 0 inside, mm */
                double w = fmin(1.0, fmax(0.0, d + 0.5)); /* one-voxel partial volume */
                TT_VOXEL(&vol, i, j, k) = (float)(60.0 + 290.0 * w);
            }
    size_t cut = sections_in_ball(ctx, &vol, 1.6), uncut = sections_in_ball(ctx, &vol, 0.0);
    fprintf(stderr, "neck: %zu sections in the ball with the widening cut, %zu without\n", cut,
            uncut);
    CHECK_EQ(cut, (size_t)0);
    CHECK(uncut != SIZE_MAX && uncut > 0);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_refuses_bad_input)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    size_t dim[3] = {16, 16, 16};
    double sp[3] = {1, 1, 1};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &vol, dim, NULL, sp, NULL));
    for (size_t i = 0; i < tt_volume_voxel_count(&vol); ++i)
        vol.data[i] = 40.0f; /* soft tissue only: no vessel */
    tt_tree *t = NULL;
    CHECK_EQ(tt_extract(ctx, &vol, NULL, &t, NULL), TT_ERR_NOT_FOUND);
    CHECK(t == NULL);
    /* the message names the stage and the problem, not a source file */
    CHECK(strstr(tt_context_message(ctx), "extract: ") != NULL);
    CHECK(strstr(tt_context_message(ctx), ".c:") == NULL);
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.has_seed = 1;
    eo.seed[0] = 1000; /* outside */
    CHECK_EQ(tt_extract(ctx, &vol, &eo, &t, NULL), TT_ERR_NOT_FOUND);
    eo.has_seed = 0;
    eo.radius_min_mm = 5;
    eo.radius_max_mm = 1;
    CHECK_EQ(tt_extract(ctx, &vol, &eo, &t, NULL), TT_ERR_USAGE);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- The real chest CTA (TotalSegmentator test case, aortic dissection) ---- */

/* Reads the chest CTA at ct_path and its four masks (chest_mask_names). */
static int read_chest(tt_context *ctx, const char *ct_path, tt_volume *ct, tt_volume mask[4])
{
    char path[4096];
    snprintf(path, sizeof path, "%s", ct_path); /* tt_test_shared's buffer is reused below */
    tt_volume_init(ct);
    for (int i = 0; i < 4; ++i)
        tt_volume_init(&mask[i]);
    CHECK_OK(ctx, tt_volume_read(ctx, path, NULL, ct));
    for (int i = 0; i < 4; ++i) {
        char rel[256];
        snprintf(rel, sizeof rel, "chest-cta/masks/%s.nii.gz", chest_mask_names[i]);
        const char *mp = tt_test_shared(rel);
        CHECK(mp != NULL);
        CHECK_OK(ctx, tt_volume_read(ctx, mp, NULL, &mask[i]));
    }
    return 0;
}

TEST(extract_chest_cta_aorta)
{
    const char *ct_path = tt_test_shared("chest-cta/ct.nii.gz");
    if (!ct_path)
        SKIP("../shared/data/chest-cta is absent");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume ct, mask[4];
    const char *const *names = chest_mask_names;
    CHECK(!read_chest(ctx, ct_path, &ct, mask));
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.has_seed = 1; /* the mid ascending aorta */
    memcpy(eo.seed, lm[3], sizeof eo.seed);
    tt_tree *t = NULL;
    tt_extract_stats st;
    CHECK_OK(ctx, tt_extract(ctx, &ct, &eo, &t, &st));
    /* the supra-aortic branches are found: >= 20 mm of centerline in each mask */
    for (int i = 1; i < 4; ++i) {
        double len = length_in(t, &mask[i]);
        fprintf(stderr, "chest CTA: %.0f mm of centerline inside %s\n", len, names[i]);
        CHECK_MSG(len >= 20.0, "%s: only %.1f mm of centerline inside", names[i], len);
    }
    fprintf(stderr, "chest CTA: %.0f mm inside the aorta mask, %zu segments (%zu cut as "
            "widening), %.2f s\n", length_in(t, &mask[0]), tt_tree_segment_count(t),
            st.widening_pruned, st.seconds_total);
    size_t path_seg[4096], npath = aortic_path(t, path_seg, 4096);
    double pin, plen = path_length(t, path_seg, npath, &mask[0], &pin);
    fprintf(stderr, "chest CTA: aortic centerline %.0f mm, %.1f %% inside masks/aorta\n", plen,
            100.0 * pin / plen);
    /* root, ascending aorta, arch, descending aorta to the mid descending
     * landmark: 464 mm (the trunk turned into the heart or stopped at the
     * arch before branches that widen past a neck were cut) */
    CHECK_MSG(plen >= 300.0, "the aortic centerline is only %.0f mm long", plen);
    CHECK_MSG(pin >= 0.95 * plen, "only %.1f %% of the aortic centerline inside the aorta mask",
              100.0 * pin / plen);
    /* Diameter at each landmark: twice the radius of the aortic centerline's
     * section nearest to it, against the report's total diameter (wall to
     * wall: true and false lumen in the dissected arch and descending
     * aorta, where the radius is the outer wall's, outer_wall.c).  Asserted
     * within 20 % from the sinuses to the mid descending aorta, with the
     * centreline within 6 mm of the landmark (the middle of the whole
     * aorta: the section's centre is the outer contour's).  Printed: the
     * annulus lies below the root (the trunk starts at the seed's nearest
     * skeleton end, in the sinuses); T12 and celiac, which the trunk does
     * not reach.  The median ray radius is a mean radius: the mean of the
     * report's largest and perpendicular diameters is printed too. */
    double lm_dist[10], lm_diam[10];
    landmark_diameters(t, path_seg, npath, lm_dist, lm_diam);
    for (int l = 0; l < 10; ++l) {
        double best = lm_dist[l], r = 0.5 * lm_diam[l];
        double err = (2.0 * r - lm[l][3]) / lm[l][3];
        double mean = 0.5 * (lm[l][3] + lm_pd[l][0]), mean_tl = 0.5 * (lm[l][4] + lm_pd[l][1]);
        double err_tl = lm[l][4] > 0 ? (2.0 * r - lm[l][4]) / lm[l][4] : NAN;
        char tl[96] = "";
        if (lm[l][4] > 0)
            snprintf(tl, sizeof tl, ", true lumen %.0f mm (%+.0f %%; mean %.1f: %+.0f %%)", lm[l][4],
                     100.0 * err_tl, mean_tl, 100.0 * (2.0 * r - mean_tl) / mean_tl);
        fprintf(stderr, "chest CTA: %-22s centerline %5.1f mm away, diameter %.1f mm vs report "
                "%.0f mm (%+.0f %%; mean %.1f: %+.0f %%)%s\n", lm_name[l], best, 2.0 * r, lm[l][3],
                100.0 * err, mean, 100.0 * (2.0 * r - mean) / mean, tl);
        if (l >= 1 && l <= 7) {
            CHECK_MSG(best < 6.0, "%s: the aortic centerline passes %.1f mm away", lm_name[l], best);
            CHECK_MSG(fabs(err) <= 0.20, "%s: diameter %.1f mm vs %.0f mm", lm_name[l], 2.0 * r,
                      lm[l][3]);
        }
    }
    tt_tree_destroy(t);
    tt_volume_free(&ct);
    for (int i = 0; i < 4; ++i)
        tt_volume_free(&mask[i]);
    tt_context_destroy(ctx);
    return 0;
}

/* The aorta is found from a seed anywhere in it, not only from the mid
 * ascending aorta: seeds at the report's landmarks from the sinuses to the
 * proximal descending aorta each give >= 300 mm of centerline inside
 * masks/aorta (the root to the mid descending aorta is ~460 mm).  Before
 * the widening cut took its reference at the seed's own radius, a seed whose
 * nearest skeleton end was a short spur into the wall (radius 0 at its
 * tip) cut the whole tree as "widening" (4, 106 and 40 mm of centerline
 * from the distal ascending aorta, mid arch and proximal descending). */
TEST(extract_chest_cta_aorta_from_any_seed)
{
    const char *ct_path = tt_test_shared("chest-cta/ct.nii.gz");
    if (!ct_path)
        SKIP("../shared/data/chest-cta is absent");
    char path[4096];
    snprintf(path, sizeof path, "%s", ct_path);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume ct, aorta;
    tt_volume_init(&ct);
    tt_volume_init(&aorta);
    CHECK_OK(ctx, tt_volume_read(ctx, path, NULL, &ct));
    const char *mp = tt_test_shared("chest-cta/masks/aorta.nii.gz");
    CHECK(mp != NULL);
    CHECK_OK(ctx, tt_volume_read(ctx, mp, NULL, &aorta));
    static const char *const name[6] = {"sinuses of Valsalva", "sinotubular junction",
                                        "mid ascending", "distal ascending", "mid arch",
                                        "proximal descending"};
    const double seed[6][3] = {{7.8, -189.6, 671.3}, {4.9, -186.1, 681.0}, {4.9, -184.5, 698.6},
                               {5.8, -178.0, 717.6}, {15.3, -172.9, 733.9}, {18.6, -156.5, 745.9}};
    for (int s = 0; s < 6; ++s) {
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        eo.has_seed = 1;
        memcpy(eo.seed, seed[s], sizeof eo.seed);
        tt_tree *t = NULL;
        tt_extract_stats st;
        CHECK_OK(ctx, tt_extract(ctx, &ct, &eo, &t, &st));
        double in = length_in(t, &aorta), all = 0;
        const tt_segment *sg = tt_tree_segments(t);
        const tt_section *sc = tt_tree_sections(t);
        for (size_t g = 0; g < tt_tree_segment_count(t); ++g)
            for (uint32_t k = 1; k < sg[g].count; ++k) {
                const tt_section *a = sc + sg[g].first + k - 1, *b = a + 1;
                all += sqrt((a->c[0] - b->c[0]) * (a->c[0] - b->c[0]) +
                            (a->c[1] - b->c[1]) * (a->c[1] - b->c[1]) +
                            (a->c[2] - b->c[2]) * (a->c[2] - b->c[2]));
            }
        fprintf(stderr, "chest CTA from the %-20s: %5.0f mm of centerline inside masks/aorta, "
                "%5.0f mm in all, %zu segments (%zu cut as widening), %zu outer-wall sections\n",
                name[s], in, all, tt_tree_segment_count(t), st.widening_pruned,
                st.outer_wall_sections);
        /* printed: the diameters at the landmarks on this seed's aortic
         * centerline, and the widest tube within 6 mm of each (what the
         * surface shows), against the report's total diameter.  Not
         * asserted: from seeds other than the test's, the skeleton of the
         * dissected segments is a braid of short branches, and the outer
         * wall is taken on fewer of them (README) */
        size_t path_seg[4096], npath = aortic_path(t, path_seg, 4096);
        double dist[10], diam[10];
        landmark_diameters(t, path_seg, npath, dist, diam);
        const tt_section *scs = tt_tree_sections(t);
        for (int l = 1; l <= 9; ++l) {
            double widest = 0; /* the surface's: the widest tube within 6 mm */
            for (size_t k = 0; k < tt_tree_section_count(t); ++k) {
                const double *c = scs[k].c;
                if (sqrt((c[0] - lm[l][0]) * (c[0] - lm[l][0]) +
                         (c[1] - lm[l][1]) * (c[1] - lm[l][1]) +
                         (c[2] - lm[l][2]) * (c[2] - lm[l][2])) < 6.0)
                    widest = fmax(widest, 2.0 * scs[k].r);
            }
            if (dist[l] < 6.0 || widest > 0)
                fprintf(stderr, "  %-22s %4.1f mm away, diameter %.1f mm vs %.0f mm (%+.0f %%), "
                        "widest within 6 mm %.1f mm (%+.0f %%)\n", lm_name[l], dist[l], diam[l],
                        lm[l][3], 100.0 * (diam[l] - lm[l][3]) / lm[l][3], widest,
                        100.0 * (widest - lm[l][3]) / lm[l][3]);
        }
        tt_tree_destroy(t);
        CHECK_MSG(in >= 300.0, "seed at the %s: only %.0f mm of centerline inside the aorta",
                  name[s], in);
    }
    tt_volume_free(&ct);
    tt_volume_free(&aorta);
    tt_context_destroy(ctx);
    return 0;
}

/* Without a seed the automatic seed lands in the aorta (the widest bright
 * tube of a chest CTA) and the tree is the aortic one: the seed and the root
 * inside masks/aorta, >= 300 mm of centreline inside it, its trunk (the
 * aortic path: root to the section nearest the celiac landmark) >= 100 mm
 * and >= 95 % inside it, and >= half of the whole centreline inside the
 * aorta or the three supra-aortic masks; the DICOM twin seeds at the same
 * voxel.  Before the seed was scored by tube
 * width (the sum of objectness of the bright component, then its most
 * tubular voxel) it lay at the edge of the descending aorta, the tree was
 * the pulmonary arterial one: root outside, 2 of 2713 mm inside masks/aorta.
 * Printed, not asserted: the supra-aortic lengths and how near the tree
 * comes to the report's landmarks (from the seed in the descending aorta
 * the tree reaches the mid arch and the left subclavian, not the ascending
 * aorta: README). */
TEST(extract_chest_cta_automatic_seed_finds_the_aorta)
{
    const char *ct_path = tt_test_shared("chest-cta/ct.nii.gz");
    if (!ct_path)
        SKIP("../shared/data/chest-cta is absent");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume ct, mask[4];
    const char *const *names = chest_mask_names;
    CHECK(!read_chest(ctx, ct_path, &ct, mask));
    tt_extract_options eo;
    tt_extract_options_default(&eo); /* no seed */
    tt_tree *t = NULL;
    tt_extract_stats st;
    CHECK_OK(ctx, tt_extract(ctx, &ct, &eo, &t, &st));
    const tt_section *sc = tt_tree_sections(t);
    const tt_segment *sg = tt_tree_segments(t);
    double all = 0, arterial = 0;
    for (size_t g = 0; g < tt_tree_segment_count(t); ++g)
        for (uint32_t k = 1; k < sg[g].count; ++k) {
            const tt_section *a = sc + sg[g].first + k - 1, *b = a + 1;
            double d = sqrt((a->c[0] - b->c[0]) * (a->c[0] - b->c[0]) +
                            (a->c[1] - b->c[1]) * (a->c[1] - b->c[1]) +
                            (a->c[2] - b->c[2]) * (a->c[2] - b->c[2]));
            all += d;
            int in = 0;
            for (int i = 0; i < 4; ++i)
                in = in || in_mask(&mask[i], b->c);
            if (in)
                arterial += d;
        }
    size_t path_seg[4096], npath = aortic_path(t, path_seg, 4096);
    double pin, plen = path_length(t, path_seg, npath, &mask[0], &pin);
    fprintf(stderr, "chest CTA, automatic seed: seed (%.1f, %.1f, %.1f) LPS %s the aorta, root "
            "(%.1f, %.1f, %.1f) %s; trunk %.0f mm, %.1f %% inside masks/aorta; centreline "
            "%.0f mm, %.1f %% inside the aorta and supra-aortic masks; %.2f s\n",
            st.seed_used[0], st.seed_used[1], st.seed_used[2],
            in_mask(&mask[0], st.seed_used) ? "inside" : "OUTSIDE", sc[0].c[0], sc[0].c[1],
            sc[0].c[2], in_mask(&mask[0], sc[0].c) ? "inside" : "OUTSIDE", plen,
            plen > 0 ? 100.0 * pin / plen : 0.0, all, all > 0 ? 100.0 * arterial / all : 0.0,
            st.seconds_total);
    CHECK_MSG(in_mask(&mask[0], st.seed_used), "the automatic seed is outside the aorta");
    CHECK_MSG(in_mask(&mask[0], sc[0].c), "the root is outside the aorta");
    double in_aorta = length_in(t, &mask[0]);
    fprintf(stderr, "chest CTA, automatic seed: %.0f mm inside masks/aorta", in_aorta);
    for (int i = 1; i < 4; ++i)
        fprintf(stderr, ", %.0f mm inside %s", length_in(t, &mask[i]), names[i]);
    fprintf(stderr, "\n");
    for (int l = 0; l < 10; ++l) { /* printed: how near the tree comes to each landmark */
        double near = INFINITY;
        for (size_t k = 0; k < tt_tree_section_count(t); ++k)
            near = fmin(near, sqrt((sc[k].c[0] - lm[l][0]) * (sc[k].c[0] - lm[l][0]) +
                                   (sc[k].c[1] - lm[l][1]) * (sc[k].c[1] - lm[l][1]) +
                                   (sc[k].c[2] - lm[l][2]) * (sc[k].c[2] - lm[l][2])));
        fprintf(stderr, "  %-22s the tree passes %.1f mm away\n", lm_name[l], near);
    }
    CHECK_MSG(in_aorta >= 300.0, "only %.0f mm of centreline inside the aorta mask", in_aorta);
    CHECK_MSG(plen >= 100.0, "the trunk is only %.0f mm long", plen);
    CHECK_MSG(pin >= 0.95 * plen, "only %.1f %% of the trunk inside the aorta mask",
              100.0 * pin / plen);
    CHECK_MSG(arterial >= 0.5 * all, "only %.1f %% of the centreline inside the aortic masks",
              100.0 * arterial / all);
    const char *dp = tt_test_shared("chest-cta/dicom"); /* its DICOM twin: the same seed */
    if (dp) {
        tt_volume dcm;
        tt_volume_init(&dcm);
        CHECK_OK(ctx, tt_volume_read(ctx, dp, NULL, &dcm));
        tt_tree *td = NULL;
        tt_extract_stats sd;
        CHECK_OK(ctx, tt_extract(ctx, &dcm, &eo, &td, &sd));
        double dd = sqrt((sd.seed_used[0] - st.seed_used[0]) * (sd.seed_used[0] - st.seed_used[0]) +
                         (sd.seed_used[1] - st.seed_used[1]) * (sd.seed_used[1] - st.seed_used[1]) +
                         (sd.seed_used[2] - st.seed_used[2]) * (sd.seed_used[2] - st.seed_used[2]));
        fprintf(stderr, "chest CTA DICOM, automatic seed (%.1f, %.1f, %.1f), %.2f mm from the "
                "NIfTI's; %zu vs %zu segments\n", sd.seed_used[0], sd.seed_used[1],
                sd.seed_used[2], dd, tt_tree_segment_count(td), tt_tree_segment_count(t));
        CHECK_MSG(dd < 0.1, "the DICOM series seeds %.1f mm from its NIfTI twin", dd);
        tt_tree_destroy(td);
        tt_volume_free(&dcm);
    }
    tt_tree_destroy(t);
    tt_volume_free(&ct);
    for (int i = 0; i < 4; ++i)
        tt_volume_free(&mask[i]);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_chest_cta_dicom_equals_nifti)
{
    const char *p = tt_test_shared("chest-cta/ct.nii.gz");
    if (!p)
        SKIP("../shared/data/chest-cta is absent");
    char nii[4096], dcm[4096];
    snprintf(nii, sizeof nii, "%s", p);
    p = tt_test_shared("chest-cta/dicom");
    if (!p)
        SKIP("../shared/data/chest-cta/dicom is absent");
    snprintf(dcm, sizeof dcm, "%s", p);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume a, b;
    tt_volume_init(&a);
    tt_volume_init(&b);
    CHECK_OK(ctx, tt_volume_read(ctx, nii, NULL, &a));
    CHECK_OK(ctx, tt_volume_read(ctx, dcm, NULL, &b));
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.has_seed = 1;
    eo.seed[0] = 4.9; /* mid ascending aorta, LPS */
    eo.seed[1] = -184.5;
    eo.seed[2] = 698.6;
    tt_tree *ta = NULL, *tb = NULL;
    CHECK_OK(ctx, tt_extract(ctx, &a, &eo, &ta, NULL));
    CHECK_OK(ctx, tt_extract(ctx, &b, &eo, &tb, NULL));
    tt_compare_result r;
    CHECK_OK(ctx, tt_tree_compare(ctx, tb, ta, NULL, &r));
    fprintf(stderr, "DICOM vs NIfTI: %zu vs %zu segments, OV %.4f AI %.4f mm radius err %.4f\n",
            tt_tree_segment_count(tb), tt_tree_segment_count(ta), r.ov, r.ai_mm,
            r.radius_error_median);
    CHECK(r.ov >= 0.999);
    CHECK(r.ai_mm < 0.01);
    CHECK(r.radius_error_median < 0.001);
    tt_tree_destroy(ta);
    tt_tree_destroy(tb);
    tt_volume_free(&a);
    tt_volume_free(&b);
    tt_context_destroy(ctx);
    return 0;
}

/* The raw tree of the chest CTA is clean (tree_clean.c), from the mid
 * ascending seed and from the automatic one: few segments, few spurs
 * (leaves shorter than 2 joint radii), radii that follow the wall (median
 * |r_i - r_i+1| / r along segments), and, from the seed, hardly any branches
 * touching away from their joints (what preparation's verification removes
 * whole branches for).  Before the cleaning (c3aa442): 150 segments, 29 of
 * 73 leaves spurs, roughness 0.116, 1558 touching slab pairs; automatic
 * seed 98 segments, 21 of 48 spurs, roughness 0.122.  The automatic seed's
 * tree keeps its two channels of the dissected descending aorta, which
 * touch (README): not asserted. */
TEST(extract_chest_cta_tree_is_clean)
{
    const char *ct_path = tt_test_shared("chest-cta/ct.nii.gz");
    if (!ct_path)
        SKIP("../shared/data/chest-cta is absent");
    char path[4096];
    snprintf(path, sizeof path, "%s", ct_path);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume ct;
    tt_volume_init(&ct);
    CHECK_OK(ctx, tt_volume_read(ctx, path, NULL, &ct));
    for (int seeded = 1; seeded >= 0; --seeded) {
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        eo.has_seed = seeded;
        memcpy(eo.seed, lm[3], sizeof eo.seed); /* mid ascending */
        tt_tree *t = NULL;
        tt_extract_stats st;
        CHECK_OK(ctx, tt_extract(ctx, &ct, &eo, &t, &st));
        tree_quality_ q;
        CHECK(tree_quality(ctx, t, &q) == 0);
        fprintf(stderr, "chest CTA, %s seed: %zu segments, %zu of %zu leaves spurs, roughness "
                "median %.3f p95 %.3f, %zu touching slab pairs, %zu leaves swallowed, %zu root "
                "sections remeasured\n",
                seeded ? "given" : "automatic", q.segments, q.spurs, q.leaves, q.rough_median,
                q.rough_p95, q.touching, st.leaves_swallowed, st.roots_remeasured);
        CHECK_MSG(q.segments <= 40, "%zu segments", q.segments);
        CHECK_MSG(q.spurs <= 5, "%zu of %zu leaves are spurs", q.spurs, q.leaves);
        CHECK_MSG(q.rough_median <= 0.06, "radius roughness median %.3f", q.rough_median);
        if (seeded) {
            CHECK_MSG(q.touching <= 50, "%zu slab pairs touch away from a joint", q.touching);
            CHECK(st.roots_remeasured > 0); /* the supra-aortic branches' roots */
        }
        tt_tree_destroy(t);
    }
    tt_volume_free(&ct);
    tt_context_destroy(ctx);
    return 0;
}
