/* The subdivided surface as tt_prepare's verification surface: preparation
 * then checks (and repairs) the surface the pipeline will really output at
 * level > 0, not the base mesh. */
#include "tubetree/modules.h"

#include <string.h>

tt_status tt_prepare_subdivided_surface(tt_context *ctx, const tt_tree *prepared, void *user,
                                        tt_mesh *surface)
{
    const tt_subdivide_options *so = user;
    tt_tile_options to;
    tt_tile_options_default(&to);
    if (so && so->level > 0)
        to.ring_scale = tt_ring_scale_for_limit();
    tt_mesh base;
    tt_mesh_init(&base);
    tt_status st = tt_tile(ctx, prepared, &to, so && so->level > 0 ? &base : surface, NULL);
    if (!st && so && so->level > 0)
        st = tt_subdivide(ctx, &base, prepared, so, surface, NULL);
    tt_mesh_free(&base);
    return st;
}

tt_status tt_prepare_for_surface(tt_context *ctx, const tt_tree *in, const tt_prepare_options *opt,
                                 const tt_subdivide_options *so, tt_tree **out,
                                 tt_tree **fit_target, tt_prepare_stats *stats)
{
    tt_prepare_options po;
    if (opt)
        po = *opt;
    else
        tt_prepare_options_default(&po);
    po.surface = NULL;
    po.surface_user = NULL;
    tt_subdivide_options plain; /* the fit guards itself: verify the plain surface */
    if (so && so->level > 0) {
        plain = *so;
        plain.fit = TT_FIT_NONE;
        po.surface = tt_prepare_subdivided_surface;
        po.surface_user = &plain;
    }
    return tt_prepare_with_target(ctx, in, &po, out, fit_target, stats);
}
