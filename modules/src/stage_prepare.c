/* Stage "prepare": the raw tree -> the prepared tree (down-sampling, clean
 * joints, curvature); --no-prepare passes the tree through unchanged. */
#include "stages.h"

#include <string.h>

static const tt_param_def params[] = {
    {"prepare", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "prepare the centerlines before tiling (--no-prepare: tile the cross-sections exactly "
     "as given, the paper's conformance mode)", "Prepare centerlines", 0, 0,
     "Tile centerlines as given",
     "do not prepare the centerlines: tile the cross-sections exactly as tracked (the paper's "
     "conformance mode; the surface may self-intersect)"},
    {"spacing-factor", TT_PARAM_DOUBLE, "1", 0.05, 20, NULL,
     "spacing of cross-sections as a factor of the local diameter", "Spacing factor", 0, 0, NULL, NULL},
    {"smooth", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "lightly smooth densely sampled centerlines (sub-voxel noise)", "Smooth", 0,
     TT_PARAM_ADVANCED, "Keep centerlines unsmoothed",
     "keep densely sampled centerlines as tracked, without the light smoothing of sub-voxel noise"},
    {"merge-joints", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "merge joints closer to each other than their radii into one n-furcation",
     "Merge joints", 0, TT_PARAM_ADVANCED, "Keep close joints apart",
     "do not merge joints closer than their radii: each stays its own bifurcation"},
    {"verify-rounds", TT_PARAM_INT, "16", 0, 100, NULL,
     "rounds of verification: make the surface, find intersecting face pairs, widen (or "
     "merge, or as a last resort drop a branch at) the joints they sit at, prepare again "
     "(0: the geometric rules only)", "Verification rounds", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"keep-radius", TT_PARAM_DOUBLE, "2", 0, 1e6, NULL,
     "a branch at least this wide (mm, mean radius) is a main vessel: never removed against "
     "self-intersections, its joint repaired or its pairs left and reported (0: off)",
     "Main vessel radius", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"keep-ratio", TT_PARAM_DOUBLE, "0.5", 0, 10, NULL,
     "a branch at least this share of its parent's radius is a main vessel (0: off); roots "
     "and the seed's segment always are", "Main vessel ratio", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"keep-tolerance", TT_PARAM_DOUBLE, "0.15", 0, 0.5, NULL,
     "a main vessel's first sections (two radii from its joint) may be thinned by up to this "
     "share of the radius to end self-intersections there", "Main vessel thinning", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {"units", TT_PARAM_ENUM, "mm", 0, 0, "mm|cm|m",
     "units of a centerline file's coordinates and radii (converted to mm)", "Units", 0,
     TT_PARAM_NO_SLICER, NULL, NULL},
    {"radius-array", TT_PARAM_STRING, NULL, 0, 0, NULL,
     "VMTK .vtp input: the point array holding the radius (default "
     "MaximumInscribedSphereRadius)", "Radius array", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"path-tolerance", TT_PARAM_DOUBLE, "0.5", 0.01, 10, NULL,
     "VMTK .vtp input: paths within this many radii of each other share their centerline",
     "Path tolerance", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

/* The extraction's seed (its facts seed_l/p/s, LPS mm): 1 when the job has it. */
static int extraction_seed(const tt_job *job, double seed[3])
{
    static const char *keys[3] = {"seed_l", "seed_p", "seed_s"};
    int found = 0;
    for (size_t i = 0; i < tt_job_fact_count(job); i++) {
        const char *stage, *key, *text;
        double v;
        tt_job_fact_get(job, i, &stage, &key, &v, &text);
        for (int k = 0; k < 3; k++)
            if (!text && !strcmp(stage, "extract") && !strcmp(key, keys[k])) {
                seed[k] = v;
                found |= 1 << k;
            }
    }
    return found == 7;
}

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    if (!tt_params_bool(p, "prepare")) {
        tt_job_set_tree(job, NULL); /* tt_job_tree() falls back to the raw tree */
        tt_job_set_fit_tree(job, NULL); /* and the fit to the sections as given */
        return TT_OK;
    }
    tt_prepare_options opt;
    tt_prepare_options_default(&opt);
    tt_opt_double_(p, "spacing-factor", &opt.spacing_factor);
    tt_opt_bool_(p, "smooth", &opt.smoothing);
    tt_opt_bool_(p, "merge-joints", &opt.merge_joints);
    tt_opt_int_(p, "verify-rounds", &opt.verify_rounds);
    tt_opt_double_(p, "keep-radius", &opt.keep_radius_mm);
    tt_opt_double_(p, "keep-ratio", &opt.keep_ratio);
    tt_opt_double_(p, "keep-tolerance", &opt.keep_radius_tolerance);
    opt.has_keep_point = extraction_seed(job, opt.keep_point); /* its segment stays */
    /* verify the surface the pipeline outputs: subdivided when level > 0
     * (the subdivide stage's level and limit), else the base mesh */
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = (int)tt_params_int(p, "level");
    tt_opt_bool_(p, "limit", &so.limit);
    tt_prepare_stats s;
    memset(&s, 0, sizeof s);
    /* prepare for topology, fit for geometry: the fit target is the cleaned
     * input, every branch of it (the prepared tree's own round cones bulge at
     * every joint, and lack what preparation dropped) */
    tt_tree *out = NULL, *fit = NULL;
    tt_status st = tt_prepare_for_surface(ctx, tt_job_raw_tree(job), &opt, &so, &out, &fit, &s);
    if (st)
        return st;
    tt_job_set_tree(job, out);
    tt_job_set_fit_tree(job, fit);
    tt_job_fact(job, "fit_target_sections", (double)tt_tree_section_count(fit));
    tt_job_fact(job, "segments_in", (double)s.segments_in);
    tt_job_fact(job, "segments_out", (double)s.segments_out);
    tt_job_fact(job, "sections_in", (double)s.sections_in);
    tt_job_fact(job, "sections_out", (double)s.sections_out);
    tt_job_fact(job, "duplicate_points", (double)s.duplicate_points);
    tt_job_fact(job, "zero_length_slabs", (double)s.zero_length_slabs);
    tt_job_fact(job, "sharp_turns", (double)s.sharp_turns);
    tt_job_fact(job, "radius_jumps", (double)s.radius_jumps);
    tt_job_fact(job, "child_sections_skipped", (double)s.child_sections_skipped);
    tt_job_fact(job, "joints_merged", (double)s.joints_merged);
    tt_job_fact(job, "short_leaves_removed", (double)s.short_leaves_removed);
    tt_job_fact(job, "parallel_siblings", (double)s.parallel_siblings);
    tt_job_fact(job, "crossing_sections_removed", (double)s.crossing_sections_removed);
    tt_job_fact(job, "crossing_unresolved", (double)s.crossing_unresolved);
    tt_job_fact(job, "verify_rounds", (double)s.verify_rounds);
    tt_job_fact(job, "joints_widened", (double)s.joints_widened);
    tt_job_fact(job, "branches_removed", (double)s.branches_removed);
    tt_job_fact(job, "self_intersections_left", (double)s.self_intersections_left);
    tt_job_fact(job, "branches_kept", (double)s.branches_kept);
    tt_job_fact(job, "kept_pairs_left", (double)s.kept_pairs_left);
    tt_job_fact(job, "radii_lowered", (double)s.radii_lowered);
    return TT_OK;
}

const tt_stage tt_stage_prepare = {"prepare", "down-sample the centerlines and clean the joints",
                                   TT_KIND_TREE, TT_KIND_TREE, params, run};
