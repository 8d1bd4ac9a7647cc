/*
 * tubetree extraction — the second floor: CT volumes and vessel tracking.
 * Includes the mesher floor (it produces a tt_tree).  Same conventions as
 * mesher.h: tt_status returns, messages in the context, LPS millimetres.
 */
#ifndef TUBETREE_EXTRACTION_H
#define TUBETREE_EXTRACTION_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* tt_volume: voxels plus geometry in LPS mm, geometry arguments in the     */
/* order (dim, origin, spacing, direction).                                  */
/* Voxel (i,j,k) is at origin + direction * (spacing .* (i,j,k)), with       */
/* direction[3*r + c] = row r, column c; column c is the LPS direction of    */
/* index axis c.  data[i + dim[0]*(j + dim[1]*k)], values in HU for CT.      */
/* ------------------------------------------------------------------------ */
typedef struct tt_volume_meta tt_volume_meta; /* DICOM identity, see below */

typedef struct tt_volume {
    size_t dim[3];
    double origin[3];
    double spacing[3];
    double direction[9];
    float *data;
    tt_volume_meta *meta; /* NULL for volumes that are not from DICOM */
    tt_context *ctx_;     /* allocator owner; private */
} tt_volume;

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_EXTRACTION_H */
