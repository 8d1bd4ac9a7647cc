/*
 * Thin adapter over OpenSubdiv 3.5's Far layer (C++ inside, C outside).
 * Only OpenSubdiv calls live behind it: uniform Catmull–Clark refinement,
 * primvar interpolation, limit projection.  Everything tubetree-specific
 * (ring scale, fit, normals from faces) is C in subdivide.c / fit.c.
 */
#ifndef TT_OSD_ADAPTER_H
#define TT_OSD_ADAPTER_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Refine `base` (quads or triangles, consistently oriented) `level` times
 * with Catmull–Clark (boundary: VTX_BOUNDARY_EDGE_ONLY, so open ends stay
 * smooth B-spline curves in their plane).  `out` (initialised, replaced)
 * receives the level-`level` quads; out->face_segment maps every child face
 * to its base face's segment when base->face_segment is set.
 * out->normals is always allocated; it is filled only when limit != 0: then
 * the final vertices are projected onto the limit surface and the normals
 * are the unit normals from the limit tangents (tan1 × tan2; zero where the
 * tangents are degenerate).
 * level 0 copies the base (and with limit projects it).
 * Errors: TT_ERR_USAGE (level outside 0..10), TT_ERR_MESH (OpenSubdiv
 * refuses the topology), TT_ERR_NOMEM, TT_ERR_LIMIT (face limit). */
tt_status tt_osd_refine(tt_context *ctx, const tt_mesh *base, int level, int limit,
                        tt_mesh *out);

#ifdef __cplusplus
}
#endif
#endif
