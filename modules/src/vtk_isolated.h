/* Private: the VTK readers (vtk_centerlines.h, vtk_io.h) behind the
 * process isolation of extraction.h (tt_isolation_set): the same contracts,
 * run in a child when isolation is enabled (vtk_isolated.c). */
#ifndef TT_VTK_ISOLATED_H
#define TT_VTK_ISOLATED_H

#include "tubetree/mesher.h"

tt_status tt_vtk_read_lines_guarded_(tt_context *ctx, const char *path, const char *radius_array,
                                     size_t *npaths, size_t **offsets, double **xyz,
                                     double **radius);
/* format: a tt_vtk_format (vtk_io.h) */
tt_status tt_vtk_read_guarded_(tt_context *ctx, const char *path, int format, tt_mesh *out,
                               char *space);

#endif
