/* tt_osd_refine in a build without OpenSubdiv (TT_WITH_OSD=OFF): subdivision
 * is not in this build; the base mesh (--level 0) is. */
#include "osd_adapter.h"

tt_status tt_osd_refine(tt_context *ctx, const tt_mesh *base, int level, int limit,
                        tt_mesh *out)
{
    (void)base, (void)out;
    return tt_error(ctx, TT_ERR_UNSUPPORTED,
                    "subdivision (level %d%s): not in this build (built without OpenSubdiv, "
                    "TT_WITH_OSD=OFF); --level 0 writes the base mesh", level,
                    limit ? ", limit surface" : "");
}
