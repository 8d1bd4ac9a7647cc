/* Stage "extract": the job's volume -> the raw centerline tree (vessel tracking). */
#include "stages.h"

#include <string.h>

/* Trees kept from a segmentation when --max-trees is not given: its
 * components (both iliac systems past a stenosis, the vertebro-basilar system
 * beside the carotids), the longest first. */
#define SEGMENTATION_TREES 16

static const tt_param_def params[] = {
    {"input-kind", TT_PARAM_ENUM, "auto", 0, 0, "auto|image|labelmap|levelset",
     "what the volume holds: an image to track the vessels in, a label image (a vessel "
     "segmentation: centerlines on its medial axis) or a level set (negative inside); auto: "
     "integer voxels with at most 256 values, 0 among them, are a label image", "Input kind", 0,
     0, NULL, NULL},
    {"label", TT_PARAM_INT, "0", 0, 1000000, NULL,
     "the label of a label image to use (0: every non-zero voxel)", "Label", 0, 0, NULL, NULL},
    {"seed", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "a point inside the vessel to start from, x,y,z in LPS mm (default: the largest bright "
     "tubular structure); repeat it for several vessels, one tree per seed; a seed whose "
     "neighbourhood reads below the vessel population (air, fat, soft tissue) is refused",
     "Seed point", 0, TT_PARAM_REPEAT, NULL, NULL},
    {"radius-min", TT_PARAM_DOUBLE, "0.5", 0.05, 100, NULL,
     "smallest vessel radius searched, mm", "Minimum radius (mm)", 0, 0, NULL, NULL},
    {"radius-max", TT_PARAM_DOUBLE, "20", 0.1, 200, NULL,
     "largest vessel radius searched, mm", "Maximum radius (mm)", 0, 0, NULL, NULL},
    {"lumen-low", TT_PARAM_DOUBLE, NULL, -2000, 1e9, NULL,
     "lower bound of the lumen, HU or the volume's units (default: learnt from the study); "
     "forces a run where the study is refused as without contrast", "Lumen low (HU)", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {"lumen-high", TT_PARAM_DOUBLE, NULL, -2000, 1e9, NULL,
     "upper bound of the lumen; brighter voxels are bone (default: automatic)",
     "Lumen high (HU)", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"vesselness", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "use the Hessian vesselness for the automatic seed and the leak guard", "Use vesselness", 0,
     TT_PARAM_ADVANCED, "Skip vesselness",
     "do not compute the Hessian vesselness: the automatic seed and the leak guard use intensity only (faster)"},
    {"outer-wall", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "where the lumen lies inside a thick layer of poorly enhanced blood (a dissection's false "
     "lumen), take the outer wall's radius and centre (the wall-to-wall diameter)", "Model the outer wall",
     0, TT_PARAM_ADVANCED, "Lumen only (no outer wall)",
     "model the contrast-enhanced lumen only, also where it lies inside a thick layer of poorly "
     "enhanced blood or thrombus"},
    {"roi-min", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "corner of a box to work in, x,y,z LPS mm (with --roi-max)", "ROI corner 1", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {"roi-max", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "opposite corner of the box to work in, x,y,z LPS mm", "ROI corner 2", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"spur-factor", TT_PARAM_DOUBLE, "2", 0, 20, NULL,
     "a leaf branch shorter than this times the radius at its junction is pruned",
     "Spur factor", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"min-branch", TT_PARAM_DOUBLE, "0", 0, 1000, NULL,
     "leaf branches shorter than this (mm) are pruned (0: 1.5 voxels)", "Minimum branch (mm)", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {"max-trees", TT_PARAM_INT, "0", 0, 1000, NULL,
     "keep this many largest trees (0: every tree whose centerline is at least 20 voxels long, "
     "up to 16)",
     "Trees kept", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"threads", TT_PARAM_INT, "2", 0, 256, NULL, "threads for the image filters (0: 2)",
     "Threads", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

#define MAX_SEEDS 64

/* Append the segments of src to dst as further trees. */
static tt_status append_tree(tt_context *ctx, tt_tree *dst, const tt_tree *src)
{
    const tt_segment *seg = tt_tree_segments(src);
    const tt_section *sec = tt_tree_sections(src);
    size_t ns = tt_tree_segment_count(src);
    int32_t *map = tt_alloc(ctx, (ns ? ns : 1) * sizeof *map);
    if (!map)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory joining the trees");
    tt_status st = TT_OK;
    for (size_t s = 0; s < ns && st == TT_OK; ++s) {
        int root = seg[s].parent < 0;
        st = tt_tree_add_segment(ctx, dst, root ? -1 : map[seg[s].parent],
                                 seg[s].count - (root ? 0 : 1),
                                 sec + seg[s].first + (root ? 0 : 1), &map[s]);
    }
    tt_free(ctx, map);
    return st;
}

/* One tt_extract per seed (or one automatic run), each tree appended as its
 * own component; stats are the first run's, counts summed. */
static tt_status extract_seeds(tt_context *ctx, const tt_volume *vol, tt_extract_options *opt,
                               double (*seeds)[3], size_t nseed, tt_tree **tree,
                               tt_extract_stats *stats)
{
    tt_status st = TT_OK;
    *tree = NULL;
    for (size_t k = 0; k < (nseed ? nseed : 1) && st == TT_OK; ++k) {
        tt_extract_stats one;
        memset(&one, 0, sizeof one);
        tt_tree *t = NULL;
        if (nseed)
            memcpy(opt->seed, seeds[k], sizeof opt->seed);
        st = tt_extract(ctx, vol, opt, &t, &one);
        if (st == TT_OK && !*tree) {
            *tree = t;
            *stats = one;
        } else if (st == TT_OK) {
            st = append_tree(ctx, *tree, t);
            tt_tree_destroy(t);
            stats->branches += one.branches;
            stats->trees += one.trees;
            stats->lumen_voxels += one.lumen_voxels;
            stats->warnings += one.warnings;
        }
    }
    if (st) {
        tt_tree_destroy(*tree);
        *tree = NULL;
    }
    return st;
}

static const char *modality_name(int m)
{
    return m == TT_MODALITY_MR ? "mr" : m == TT_MODALITY_UNKNOWN ? "unknown" : "ct";
}

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    tt_extract_options opt;
    tt_extract_options_default(&opt);
    tt_opt_double_(p, "radius-min", &opt.radius_min_mm);
    tt_opt_double_(p, "radius-max", &opt.radius_max_mm);
    if (opt.radius_min_mm >= opt.radius_max_mm)
        return tt_error(ctx, TT_ERR_USAGE, "--radius-min (%g) must be below --radius-max (%g)",
                        opt.radius_min_mm, opt.radius_max_mm);
    double seeds[MAX_SEEDS][3];
    size_t nseed = tt_params_points(p, "seed", seeds, MAX_SEEDS);
    opt.has_seed = nseed > 0;
    int mod = tt_params_enum(p, "modality"); /* the read stage's: auto|ct|mr|any */
    opt.modality = mod == 1 ? TT_MODALITY_CT : mod == 2 ? TT_MODALITY_MR : TT_MODALITY_AUTO;
    if (tt_params_string(p, "lumen-low"))
        opt.lumen_low_hu = tt_params_double(p, "lumen-low");
    if (tt_params_string(p, "lumen-high"))
        opt.lumen_high_hu = tt_params_double(p, "lumen-high");
    tt_opt_bool_(p, "vesselness", &opt.use_vesselness);
    tt_opt_bool_(p, "outer-wall", &opt.outer_wall);
    int a = tt_params_point(p, "roi-min", opt.roi_min), b = tt_params_point(p, "roi-max", opt.roi_max);
    if (a != b)
        return tt_error(ctx, TT_ERR_USAGE, "--roi-min and --roi-max go together");
    opt.has_roi = a && b;
    tt_opt_double_(p, "spur-factor", &opt.spur_factor);
    tt_opt_double_(p, "min-branch", &opt.min_branch_mm);
    if (tt_params_is_set(p, "max-trees"))
        opt.max_trees = (size_t)tt_params_int(p, "max-trees");
    tt_opt_int_(p, "threads", &opt.threads);
    tt_extract_stats stats;
    memset(&stats, 0, sizeof stats);
    tt_tree *tree = NULL;
    const tt_volume *vol = tt_job_volume(job);
    tt_input_kind kind = (tt_input_kind)tt_params_enum(p, "input-kind");
    if (kind == TT_INPUT_AUTO)
        kind = tt_volume_guess_kind(vol, NULL, 0, NULL);
    tt_job_fact_text(job, "input_kind", tt_input_kind_name(kind));
    tt_status st;
    if (kind == TT_INPUT_LABELMAP || kind == TT_INPUT_LEVELSET) {
        /* a segmentation: its mask's medial axis; every component above the
         * skeleton's floor is a tree unless --max-trees says otherwise */
        if (!tt_params_is_set(p, "max-trees"))
            opt.max_trees = SEGMENTATION_TREES;
        int label = tt_params_int(p, "label");
        if (nseed) /* the first seed picks the tree to root first */
            memcpy(opt.seed, seeds[0], sizeof opt.seed);
        uint8_t *mask = NULL;
        size_t inside = 0;
        st = tt_volume_mask(ctx, vol, kind, label, &mask, &inside);
        if (st)
            return st;
        st = tt_mask_centerlines(ctx, vol, mask, &opt, &tree, &stats);
        tt_free(ctx, mask);
        if (st)
            return st;
        tt_job_fact(job, "label", label);
        tt_job_fact(job, "mask_voxels", (double)inside);
    } else if ((st = extract_seeds(ctx, vol, &opt, seeds, nseed, &tree, &stats)))
        return st;
    tt_job_set_raw_tree(job, tree);
    tt_job_fact(job, "branches", (double)stats.branches);
    tt_job_fact(job, "trees", (double)stats.trees);
    tt_job_fact(job, "roi_voxels", (double)stats.roi_voxels);
    tt_job_fact(job, "lumen_voxels", (double)stats.lumen_voxels);
    tt_job_fact(job, "skeleton_voxels", (double)stats.skeleton_voxels);
    tt_job_fact(job, "spurs_pruned", (double)stats.spurs_pruned);
    tt_job_fact(job, "cycles_broken", (double)stats.cycles_broken);
    tt_job_fact(job, "outer_wall_sections", (double)stats.outer_wall_sections);
    tt_job_fact(job, "leaves_swallowed", (double)stats.leaves_swallowed);
    tt_job_fact(job, "roots_remeasured", (double)stats.roots_remeasured);
    if (kind != TT_INPUT_LABELMAP && kind != TT_INPUT_LEVELSET) { /* intensities read */
        tt_job_fact_text(job, "modality", modality_name(stats.modality));
        tt_job_fact_text(job, "modality_evidence", stats.modality_why);
        if (stats.modality == TT_MODALITY_UNKNOWN)
            tt_warn(ctx, "extract: unknown units: %s; nothing says MR, so the lumen band is learnt "
                    "from the data as for MR (--modality ct|mr says what the study is)",
                    stats.modality_why);
    }
    tt_job_fact(job, "vessel_value", stats.vessel_value);
    tt_job_fact(job, "surroundings_value", stats.tissue_value);
    tt_job_fact(job, "bone_shell", stats.bone_shell);
    tt_job_fact(job, "candidates_refused", (double)stats.candidates_refused);
    tt_job_fact(job, "plausibility_warnings", (double)stats.warnings);
    tt_job_fact(job, "seeds", (double)nseed);
    tt_job_fact(job, "widening_pruned", (double)stats.widening_pruned);
    tt_job_fact(job, "wide_removed", (double)stats.wide_removed);
    tt_job_fact(job, "leak_stopped", (double)stats.leak_stopped);
    tt_job_fact(job, "necks_cut", (double)stats.necks_cut);
    tt_job_fact(job, "neck_voxels_cut", (double)stats.neck_voxels_cut);
    tt_job_fact(job, "low_hu", stats.low_hu);
    tt_job_fact(job, "high_hu", stats.high_hu);
    tt_job_fact(job, "seed_l", stats.seed_used[0]);
    tt_job_fact(job, "seed_p", stats.seed_used[1]);
    tt_job_fact(job, "seed_s", stats.seed_used[2]);
    tt_job_fact(job, "seconds_vesselness", stats.seconds_vesselness);
    tt_job_fact(job, "seconds_lumen", stats.seconds_lumen);
    tt_job_fact(job, "seconds_thinning", stats.seconds_thinning);
    return TT_OK;
}

const tt_stage tt_stage_extract = {"extract", "track the vessels into a centerline tree with radii",
                                   TT_KIND_VOLUME, TT_KIND_TREE, params, run};
