/* Segmentations in, after the extract stage: the mask of the segmentation a
 * job was built from (stages.h), for the stages that use it again (the wall
 * in subdivide, the inscribed radii in export). */
#include "stages.h"

#include "tubetree/extraction.h"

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
