/* Private: the declared sizes of a VTK XML PolyData (.vtp) file checked
 * against the file before VTK reads it (vtp_precheck.c).
 *
 * vtkXMLPolyDataReader allocates its arrays from the Piece attributes
 * (NumberOfPoints, NumberOfVerts/Lines/Strips/Polys) before it reads any
 * data, so one mutated digit asks for gigabytes; and a Points DataArray
 * without NumberOfComponents="3" makes VTK 9.1 leak the arrays it made.
 * This check reads only the XML tags before the appended data. */
#ifndef TT_VTP_PRECHECK_H
#define TT_VTP_PRECHECK_H

#include "tubetree/mesher.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* TT_OK, or a tt_error naming path: TT_ERR_PARSE when a count is not a
 * number, the Points array is not 3-component, or the counts need more
 * bytes than the file holds (compressed files: times the compressor's
 * largest ratio); TT_ERR_LIMIT when the points exceed max_points or the
 * cells max_cells (0 = no limit; limit_name names the option, e.g.
 * "--max-nodes"). */
tt_status tt_vtp_precheck_(tt_context *ctx, const char *path, uint64_t max_points,
                           uint64_t max_cells, const char *limit_name);

#ifdef __cplusplus
}
#endif

#endif
