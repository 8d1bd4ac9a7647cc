/* Segmentations in, after the extract stage: the mask of the segmentation a
 * job was built from (stages.h), for the stages that use it again (the wall
 * in subdivide, the inscribed radii in export). */
#include "stages.h"

#include "tubetree/extraction.h"

#include <math.h>
#include <string.h>

tt_status tt_job_segmentation_mask_(tt_context *ctx, const tt_params *p, tt_job *job,
                                    uint8_t **mask)
{
    *mask = NULL;
    const char *kind = NULL;
    for (size_t i = 0; i < tt_job_fact_count(job); ++i) {
        const char *stage, *key, *text;
        tt_job_fact_get(job, i, &stage, &key, NULL, &text);
        if (stage && key && text && strcmp(stage, "extract") == 0 &&
            strcmp(key, "input_kind") == 0)
            kind = text;
    }
    tt_volume *vol = tt_job_volume(job);
    if (!kind || !vol || !vol->data)
        return TT_OK;
    tt_input_kind k = strcmp(kind, "labelmap") == 0   ? TT_INPUT_LABELMAP
                      : strcmp(kind, "levelset") == 0 ? TT_INPUT_LEVELSET
                                                      : TT_INPUT_IMAGE;
    if (k == TT_INPUT_IMAGE)
        return TT_OK;
    return tt_volume_mask(ctx, vol, k, (int)tt_params_int(p, "label"), mask, NULL);
}

tt_status tt_tree_inscribed_radii_(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                                   const tt_tree *tree, tt_tree **out, size_t *outside)
{
    *out = NULL;
    *outside = 0;
    size_t n = 0;
    double *xyz = NULL, *r = NULL;
    int64_t *parent = NULL;
    tt_status st = tt_tree_to_points(ctx, tree, &n, &xyz, &r, &parent);
    double hmin = fmin(grid->spacing[0], fmin(grid->spacing[1], grid->spacing[2]));
    for (size_t i = 0; st == TT_OK && i < n; ++i) {
        double R = tt_mask_inscribed_radius(grid, mask, xyz + 3 * i, 2.0 * r[i] + 4.0 * hmin);
        if (!(R > 0.5 * hmin)) { /* outside the mask (a cap's centre): half a voxel */
            R = 0.5 * hmin;
            (*outside)++;
        }
        r[i] = R;
    }
    if (st == TT_OK && n)
        st = tt_tree_from_points(ctx, n, xyz, r, parent, NULL, out);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    tt_free(ctx, parent);
    return st;
}
