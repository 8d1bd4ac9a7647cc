/*
 * Thin adapter over VTK 9.1 for centerline polylines (C++ inside, C outside):
 * vtkXMLPolyDataReader / vtkXMLPolyDataWriter on .vtp files holding lines and
 * one point array of radii (VMTK: MaximumInscribedSphereRadius).  No
 * geometry here: splitting paths into a tree is tt_tree_from_paths (mesher),
 * the tree -> lines conversion is centerlines.c.
 */
#ifndef TT_VTK_CENTERLINES_H
#define TT_VTK_CENTERLINES_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Every line cell (and every polyline of a vtkPolyLine) of the file as a
 * path -- or, when the file has the cell arrays CenterlineIds and TractIds
 * (vmtkbranchextractor's tracts), every centerline as one path, its tracts
 * joined in TractIds order.  A SPACE field "RAS" is converted to LPS.  Out: *offsets [npaths + 1], *xyz [3 * total], *radius [total], allocated
 * with tt_alloc (caller frees with tt_free).  radius_array NULL means
 * "MaximumInscribedSphereRadius"; the array must be a 1-component point
 * array (the message lists the point arrays the file has). */
tt_status tt_vtk_read_lines(tt_context *ctx, const char *path, const char *radius_array,
                            size_t *npaths, size_t **offsets, double **xyz, double **radius);

/* Centerlines the way VMTK writes them after vmtkbranchextractor and
 * vmtkcenterlineattributes: one line cell per tract, point arrays radius
 * (radius_array, NULL = "MaximumInscribedSphereRadius") and Abscissas, cell
 * arrays CenterlineIds, TractIds, Blanking and GroupIds, the SPACE field. */
typedef struct tt_vtk_lines {
    size_t ncells;
    const size_t *offsets;         /* [ncells + 1] */
    const double *xyz, *radius;    /* [3 * total], [total] */
    const double *abscissa;        /* [total] or NULL */
    const int32_t *centerline_id, *tract_id, *blanking, *group_id; /* [ncells] or NULL */
    const char *space;             /* "LPS" / "RAS" or NULL (no field) */
    const char *radius_array;
} tt_vtk_lines;
tt_status tt_vtk_write_centerlines(tt_context *ctx, const char *path, const tt_vtk_lines *lines);

/* Writes the lines (same layout) with the radius as point array
 * radius_array (NULL = "MaximumInscribedSphereRadius") through a temporary
 * name, renamed onto path at the end. */
tt_status tt_vtk_write_lines(tt_context *ctx, const char *path, const char *radius_array,
                             size_t npaths, const size_t *offsets, const double *xyz,
                             const double *radius);

#ifdef __cplusplus
}
#endif
#endif
