/*
 * tubetree segmentation — DICOM Surface Segmentation and label maps of the surface.
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_SEGMENTATION_H
#define TUBETREE_SEGMENTATION_H

#include "tubetree/extraction.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* DICOM Surface Segmentation.  GDCM writes it (gdcm_seg.cxx); */
/* everything else — UIDs, triangles, the source's identity — is C.         */
/* ======================================================================== */
typedef struct tt_seg_options {
    const char *label;             /* Segment Label (default "Vessels")                   */
    const char *description;       /* Segment Description, or NULL                        */
    const char *series_description;/* default "tubetree vessel surface"                   */
    const char *algorithm_name;    /* default "tubetree"                                  */
    const char *algorithm_version; /* default TT_VERSION_STRING                           */
    /* Segmented Property Type (code value, scheme, meaning), e.g. SCT 59820001
     * "Blood vessel" (default) or SCT 51114001 "Artery".  The category is always
     * SCT 91723000 "Anatomical Structure". */
    const char *type_code, *type_scheme, *type_meaning;
    unsigned char color[3];        /* sRGB, stored as CIELab (default 216, 101, 79)      */
    double opacity;                /* Recommended Presentation Opacity (default 1)        */
    int series_number;             /* default 9001                                       */
    /* 0: fresh UIDs (2.25.<random seed>, tt_dicom_uid) for the new series and instance.
     * 1: UIDs derived from the source series UID, the label and the surface's
     *    points and faces, so the same input gives the same UIDs (and, with
     *    SOURCE_DATE_EPOCH set, the same bytes). */
    int reproducible_uids;
} tt_seg_options;

void tt_seg_options_default(tt_seg_options *opt);

/* Write `surface` (quads or triangles, LPS mm, outward orientation) as a DICOM
 * Surface Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.5, explicit VR
 * little endian) to path (temporary name, renamed at the end).  With a source
 * the file joins the CT's Patient, Study and Frame of Reference and references
 * its series and every instance (Referenced Series Sequence and Segment Surface
 * Source Instance Sequence); source == NULL makes a new Study and Frame of
 * Reference and records a warning.  Points are stored as 32-bit floats;
 * quads are split into two triangles each (tt_mesh_triangulate); indices are
 * 32-bit, 1-based (Long Triangle Point Index List).  opt may be NULL. */
tt_status tt_write_surface_segmentation(tt_context *ctx, const tt_mesh *surface,
                                        const tt_volume_meta *source,
                                        const tt_seg_options *opt, const char *path);

/* What tt_read_surface_segmentation finds besides the mesh (UIDs <= 64 chars). */
typedef struct tt_seg_info {
    char sop_class_uid[65], sop_instance_uid[65], series_uid[65], study_uid[65];
    char frame_of_reference_uid[65];
    char referenced_series_uid[65];   /* first item of the Referenced Series Sequence */
    size_t referenced_instances;      /* instances listed for that series              */
    char label[65];                   /* Segment Label of the first segment            */
    char transfer_syntax[65];
} tt_seg_info;

/* Read the first surface of a Surface Segmentation file into `out` (initialised,
 * replaced): triangles, points as stored (float -> double), indices made
 * 0-based.  info may be NULL.  Errors name the file and what is missing. */
tt_status tt_read_surface_segmentation(tt_context *ctx, const char *path, tt_mesh *out,
                                       tt_seg_info *info);

/* ======================================================================== */
/* Label maps: the surface voxelised on the CT's grid, for                 */
/* viewers that show label maps (3D Slicer, OHIF) rather than surfaces:     */
/* a NIfTI/NRRD label map (tt_labelmap_write) and a DICOM Segmentation.     */
/* ======================================================================== */

/* The closed surface voxelised on the grid of `grid` (its geometry;
 * grid->data is not read): *mask[dim[0]*dim[1]*dim[2]] (tt_alloc'ed, voxel
 * order as tt_volume data) is 1 where the voxel centre lies inside, else 0.
 * Inside = an odd number of crossings of the surface below the voxel on a
 * line along the grid's third index axis (ray parity; the lines are offset
 * by 1e-4 voxel so they miss vertices and edges).  Quads or triangles, LPS
 * mm.  *inside (may be NULL) = voxels set.  Cost: faces x the columns
 * their footprint covers, plus sorting the crossings of each column. */
tt_status tt_surface_labelmap(tt_context *ctx, const tt_mesh *surface, const tt_volume *grid,
                              uint8_t **mask, size_t *inside);

/* Write mask (as tt_surface_labelmap's, 0 / nonzero) as a DICOM
 * Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.4, Segmentation Type
 * BINARY, explicit VR little endian): one 1-bit frame per slice of the grid
 * (frame k = slice k, rows along index j, columns along index i), one
 * segment with opt's label, codes and colour (tt_seg_options as for the
 * Surface Segmentation; opt NULL = defaults, series "tubetree vessel
 * labelmap").  With a source it joins the CT's Patient, Study and Frame of
 * Reference and references its series and instances (Common Instance
 * Reference); when the grid's slices are the source's instances (not
 * resampled) each frame names its slice (Derivation Image).  source NULL:
 * a new Study and Frame of Reference, with a warning.  Temporary name,
 * renamed at the end. */
tt_status tt_write_labelmap_segmentation(tt_context *ctx, const tt_volume *grid,
                                         const uint8_t *mask, const tt_volume_meta *source,
                                         const tt_seg_options *opt, const char *path);

/* Read a BINARY Segmentation whose frames lie on slices of `grid` (same
 * rows, columns and orientation; each frame's position on a slice) into
 * *mask (tt_alloc'ed, voxel order; the union of its segments; slices
 * without a frame are 0).  info may be NULL.  Errors name the file and what
 * does not match. */
tt_status tt_read_labelmap_segmentation(tt_context *ctx, const char *path, const tt_volume *grid,
                                        uint8_t **mask, tt_seg_info *info);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_SEGMENTATION_H */
