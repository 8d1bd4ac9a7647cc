/* Stage "subdivide": the base mesh -> the smooth surface (Catmull–Clark). */
#include "stages.h"
#include "tubetree/extraction.h"

#include <string.h>

static const tt_param_def params[] = {
    {"level", TT_PARAM_INT, "2", 0, 10, NULL,
     "Catmull-Clark subdivision level (0: the base mesh; each level has 4 times the quads)",
     "Subdivision level", 0, 0, NULL, NULL},
    {"limit", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "project the final level onto the limit surface", "Limit surface", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"fit", TT_PARAM_ENUM, "ideal", 0, 0, "ideal|none",
     "fit the surface to the measured radii (ideal) or keep plain Catmull-Clark (none)",
     "Radius fit", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"mask-wall", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "from a segmentation: pull the surface onto the mask's wall (sections as segmented, not "
     "round)", "Surface on the mask's wall", 0, TT_PARAM_ADVANCED, "Round tubes",
     "from a segmentation: keep the round tubes of the centerline radii"},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

/* A segmentation's surface onto its mask's wall (tt_mesh_to_mask_wall). */
static tt_status mask_wall(tt_context *ctx, const tt_params *p, tt_job *job, tt_mesh *surface)
{
    if (!tt_params_bool(p, "mask-wall"))
        return TT_OK;
    uint8_t *mask = NULL;
    tt_status st = tt_job_segmentation_mask_(ctx, p, job, &mask);
    if (st || !mask)
        return st;
    tt_mask_wall_stats w;
    st = tt_mesh_to_mask_wall(ctx, tt_job_volume(job), mask, surface, 0.0, &w);
    tt_free(ctx, mask);
    if (st)
        return st;
    tt_job_fact(job, "wall_points_moved", (double)w.moved);
    tt_job_fact(job, "wall_median_mm", w.median_mm);
    tt_job_fact(job, "wall_max_mm", w.max_mm);
    tt_job_fact(job, "wall_pairs_restored", (double)w.restored);
    tt_job_fact(job, "wall_points_held", (double)w.held);
    return TT_OK;
}

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    tt_mesh *surface = tt_job_surface(job);
    tt_mesh_free(surface);
    if (tt_params_int(p, "level") == 0)
        return TT_OK; /* the final mesh is the base mesh */
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.level = (int)tt_params_int(p, "level"); /* always: tile places its rings by it */
    tt_opt_bool_(p, "limit", &opt.limit);
    if (tt_params_is_set(p, "fit"))
        opt.fit = tt_params_enum(p, "fit") == 1 ? TT_FIT_NONE : TT_FIT_IDEAL;
    tt_subdivide_stats s;
    memset(&s, 0, sizeof s);
    /* the fit (and its figures) against the fit target: the user's geometry */
    tt_status st =
        tt_subdivide(ctx, tt_job_base_mesh(job), tt_job_fit_tree(job), &opt, surface, &s);
    if (st)
        return st;
    tt_job_fact(job, "level", s.level);
    tt_job_fact(job, "faces", (double)s.faces);
    tt_job_fact(job, "points", (double)s.points);
    tt_job_fact(job, "fitted", s.fitted);
    if (s.fitted) {
        tt_job_fact(job, "tube_p95_before_fit", s.before_fit.tube_p95);
        tt_job_fact(job, "joint_p95_before_fit", s.before_fit.joint_p95);
        tt_job_fact(job, "tube_p95", s.after_fit.tube_p95);
        tt_job_fact(job, "joint_p95", s.after_fit.joint_p95);
    }
    return mask_wall(ctx, p, job, surface);
}

const tt_stage tt_stage_subdivide = {"subdivide", "subdivide the base mesh into a smooth surface",
                                     TT_KIND_MESH, TT_KIND_MESH, params, run};
