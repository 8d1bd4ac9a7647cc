/*
 * The identity of a new DICOM segmentation object, shared by the Surface
 * Segmentation (surface_seg.c) and the labelmap Segmentation
 * (labelmap_seg.c): the source CT's Patient, Study and Frame of Reference
 * (or new ones, with a warning), UIDs (random, or derived from what makes
 * the object that object), dates, codes and labels.  Internal.
 */
#ifndef TT_SEG_IDENTITY_H
#define TT_SEG_IDENTITY_H

#include "gdcm_seg.h"
#include "tubetree/modules.h"

/* The strings tt_gdcm_seg_input's identity fields point at. */
typedef struct tt_seg_identity_ {
    char series_uid[TT_UID_SIZE], sop_uid[TT_UID_SIZE], study_uid[TT_UID_SIZE];
    char for_uid[TT_UID_SIZE], dimension_uid[TT_UID_SIZE];
    char date[9], time[7], content_label[17];
} tt_seg_identity_;

/* One piece of what a reproducible object's UIDs are derived from. */
typedef struct tt_seg_digest_part_ {
    const void *data;
    size_t size;
} tt_seg_digest_part_;

/* Fill in's identity fields (everything but the surface or frames) from
 * source (NULL or without a Study/Frame of Reference: new ones, and a
 * warning naming path) and opt.  kind ("surface", "labelmap") names the
 * UIDs; with opt->reproducible_uids they derive from kind, the source
 * series, the label and parts[0..nparts).  Returns 1 when the object joins
 * the source's Study and Frame of Reference. */
int tt_seg_identity_fill_(tt_context *ctx, const tt_volume_meta *source, const tt_seg_options *opt,
                          const char *kind, const tt_seg_digest_part_ *parts, size_t nparts,
                          const char *series_description, const char *path,
                          tt_seg_identity_ *id, tt_gdcm_seg_input *in);

#endif
