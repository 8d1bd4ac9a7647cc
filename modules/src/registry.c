/* The static stage registry (FFmpeg-style list): the stages in pipeline
 * order.  Add a stage: define it in stage_<name>.c, declare it in stages.h,
 * add one line here. */
#include "stages.h"

#include <string.h>

static const tt_stage *const stages[] = {
    &tt_stage_read,
    &tt_stage_extract,
    &tt_stage_prepare,
    &tt_stage_tile,
    &tt_stage_subdivide,
    &tt_stage_export,
    NULL,
};

const tt_stage *const *tt_stages(void) { return stages; }

size_t tt_stage_count(void) { return sizeof stages / sizeof stages[0] - 1; }

const tt_stage *tt_stage_find(const char *name)
{
    for (size_t i = 0; name && stages[i]; i++)
        if (!strcmp(stages[i]->name, name))
            return stages[i];
    return NULL;
}

int tt_stage_index(const tt_stage *stage)
{
    for (int i = 0; stages[i]; i++)
        if (stages[i] == stage)
            return i;
    return -1;
}

const tt_param_def *tt_param_find(const char *name, const tt_stage **stage)
{
    for (size_t i = 0; name && stages[i]; i++)
        for (const tt_param_def *d = stages[i]->params; d && d->name; d++)
            if (!strcmp(d->name, name)) {
                if (stage)
                    *stage = stages[i];
                return d;
            }
    return NULL;
}

const char *tt_kind_name(tt_kind kind)
{
    switch (kind) {
    case TT_KIND_PATH: return "path";
    case TT_KIND_VOLUME: return "volume";
    case TT_KIND_TREE: return "tree";
    case TT_KIND_MESH: return "mesh";
    case TT_KIND_NONE:
    default: return "none";
    }
}
