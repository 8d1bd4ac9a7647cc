/* Binary STL writer (own C: VTK's vtkSTLWriter needs ~3 s for 3.2 M
 * triangles, this one streams them through a buffer).  Reading stays with
 * VTK's vtkSTLReader (vtk_io.h). */
#ifndef TT_STL_H
#define TT_STL_H

#include "tubetree/mesher.h"

/* mesh: triangles.  header: up to 80 bytes, space padded (e.g.
 * "tubetree 0.1.0 SPACE=LPS").  Facet normals from the vertex order
 * (right-hand rule, unit, 0 for degenerate triangles), float32 little-endian,
 * attribute byte count 0.  Written through a temporary file. */
tt_status tt_stl_write(tt_context *ctx, const tt_mesh *mesh, const char *path, const char *header);

/* Welds a triangle soup as read (vtk_io.h reads STL without VTK's merging):
 * points of equal coordinates become one, numbered in order of first
 * appearance, and triangles left with a repeated point are dropped —
 * the result of vtkSTLReader's MergingOn, in linear time. */
tt_status tt_stl_weld(tt_context *ctx, tt_mesh *mesh);

#endif
