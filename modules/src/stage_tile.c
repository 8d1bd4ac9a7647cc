/* Stage "tile": the prepared tree -> the quad base mesh (the paper, §2.3). */
#include "stages.h"

#include <string.h>

static const tt_param_def params[] = {
    {"caps", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "close the root and every leaf with one quad (a closed surface)", "Close ends", 0, 0, "Leave ends open",
     "do not close the root and the leaves: the surface is open at every vessel end"},
    {"straightest", TT_PARAM_ENUM, "direction", 0, 0, "direction|diameter|subtree",
     "which forward child continues a joint's segment: the most aligned (the paper), the "
     "widest, or the one with the largest sub-tree", "Straightest child", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    tt_tile_options opt;
    tt_tile_options_default(&opt);
    opt.straightest = (tt_straightest)tt_params_enum(p, "straightest");
    opt.caps = tt_params_bool(p, "caps");
    /* Subdivided surfaces shrink towards the limit: place the rings so that
     * the limit has the measured radius (level 0 keeps them on the circle). */
    if (tt_params_int(p, "level") > 0)
        opt.ring_scale = tt_ring_scale_for_limit();
    tt_tile_stats stats;
    memset(&stats, 0, sizeof stats);
    tt_mesh_free(tt_job_surface(job)); /* a new base makes an old surface stale */
    tt_status st = tt_tile(ctx, tt_job_tree(job), &opt, tt_job_base_mesh(job), &stats);
    if (st)
        return st;
    tt_job_set_tile_stats(job, &stats);
    tt_job_fact(job, "components", (double)stats.components);
    tt_job_fact(job, "branches", (double)stats.branches);
    tt_job_fact(job, "quads", (double)stats.quads);
    tt_job_fact(job, "ring_scale", opt.ring_scale);
    return TT_OK;
}

const tt_stage tt_stage_tile = {"tile", "tile the tree into a quad base mesh", TT_KIND_TREE,
                                TT_KIND_MESH, params, run};
