/*
 * Thin adapter over OpenSubdiv 3.5's Far layer (C++ inside, C outside).
 * Only OpenSubdiv calls live behind it: uniform Catmull–Clark refinement,
 * primvar interpolation, limit projection.  Everything tubetree-specific
 * (ring scale, fit, normals from faces) is C in subdivide.c and mesher's fit.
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
 * receives the points and faces of level `level` (quads for level >= 1).
 * Face order is parent-major (checked against Far on every call): the
 * children of base face f are the consecutive faces [f·k, (f+1)·k), k = 4^level
 * for a quad base, 3·4^(level-1) for a triangle base; the caller derives
 * face_segment from it (out->face_segment stays NULL).
 * Without limit out->normals stays NULL (the caller computes face normals
 * once Far's memory is free).  With limit != 0 the final vertices are
 * projected onto the limit surface and out->normals holds the unit normals
 * from the limit tangents (tan1 × tan2; zero where they are degenerate).
 * level 0 copies the base (and with limit projects it).
 * Errors: TT_ERR_USAGE (level outside 0..10), TT_ERR_MESH (OpenSubdiv
 * refuses the topology), TT_ERR_NOMEM, TT_ERR_LIMIT (face limit). */
tt_status tt_osd_refine(tt_context *ctx, const tt_mesh *base, int level, int limit,
                        tt_mesh *out);

#ifdef __cplusplus
}
#endif
#endif
