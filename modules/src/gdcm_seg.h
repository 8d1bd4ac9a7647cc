/*
 * Thin extern "C" adapter to GDCM 3.0 for DICOM Surface Segmentation and
 * the labelmap (binary) Segmentation (gdcm_seg.cxx).  Plain arrays and strings in, a file out; nothing decided
 * here: the UIDs, dates, codes, triangles and the source's identity all come
 * ready from surface_seg.c.  GDCM traps handled here (see NOTES.md): explicit
 * VR little endian set before writing, the Type 2 sequences GDCM omits
 * (Segment Surface Source Instance Sequence, Surface Points Normals Sequence)
 * created beforehand; GDCM 3.0.21 writes triangles as the 32-bit Long
 * Triangle Point Index List (0066,0041) OL itself.
 */
#ifndef TT_GDCM_SEG_H
#define TT_GDCM_SEG_H

#include <stddef.h>

/* Returned instead of -1 when the library ran out of memory (std::bad_alloc):
 * the caller reports TT_ERR_NOMEM. */
#ifndef TT_ADAPTER_NOMEM
#define TT_ADAPTER_NOMEM (-2)
#endif
#include <stdint.h>

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Every string is NUL-terminated; "" = empty (Type 2) or absent. */
typedef struct tt_gdcm_seg_input {
    const float *points;        /* [3 * point_count], LPS mm */
    size_t point_count;
    const float *normals;       /* [3 * point_count] unit, or NULL */
    const uint32_t *triangles;  /* [3 * triangle_count], 1-based */
    size_t triangle_count;

    const char *charset;        /* Specific Character Set, "" = default repertoire */
    const char *patient_name, *patient_id, *patient_birth_date, *patient_sex;
    const char *study_uid, *study_date, *study_time, *study_id, *study_description;
    const char *frame_of_reference_uid;
    const char *series_uid, *sop_instance_uid, *series_description;
    int series_number;
    const char *content_date, *content_time; /* DA, TM (UTC) */
    const char *manufacturer, *model_name, *device_serial, *software_version;

    /* the source series and its instances (stride TT_GDCM_UID, count 0 = none) */
    const char *source_series_uid, *source_sop_class_uid;
    const char *source_instance_uids;
    size_t source_instance_count;

    const char *content_label;  /* CS, <= 16 chars, [A-Z0-9_ ] */
    const char *label, *description;
    const char *algorithm_name, *algorithm_version;
    const char *type_code, *type_scheme, *type_meaning;
    unsigned char color[3];     /* sRGB */
    double opacity;
    int finite_volume;          /* 1 yes, 0 no, -1 unknown */
    int manifold;               /* 1 yes, 0 no, -1 unknown */
} tt_gdcm_seg_input;

#define TT_GDCM_UID 65

/* Write the Surface Segmentation to `path` (the caller renames it).  Returns
 * 0, or -1 with a message in err[errlen]. */
int tt_gdcm_write_surface_seg(const tt_gdcm_seg_input *in, const char *path, char *err,
                              size_t errlen);

/* What tt_gdcm_read_surface_seg returns.  points/triangles are allocated with
 * tt_alloc(ctx) and become the caller's. */
typedef struct tt_gdcm_seg_read {
    float *points;        /* [3 * point_count] */
    size_t point_count;
    uint32_t *triangles;  /* [3 * triangle_count], as stored (1-based) */
    size_t triangle_count;
    char sop_class_uid[TT_GDCM_UID], sop_instance_uid[TT_GDCM_UID];
    char series_uid[TT_GDCM_UID], study_uid[TT_GDCM_UID], frame_of_reference_uid[TT_GDCM_UID];
    char referenced_series_uid[TT_GDCM_UID];
    size_t referenced_instances;
    char label[TT_GDCM_UID];
    char transfer_syntax[TT_GDCM_UID];
} tt_gdcm_seg_read;

/* Read the first surface of the first Surface Sequence item.  Returns 0, or
 * -1 with a message (what is missing) in err[errlen]; nothing is left
 * allocated on failure. */
int tt_gdcm_read_surface_seg(tt_context *ctx, const char *path, tt_gdcm_seg_read *out, char *err,
                             size_t errlen);


/* ---- Labelmap Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.4) ---- */
/* Binary frames: frame f is the plane k = f of the grid, pixel (row r,
 * column c) its voxel (i = c, j = r); one segment (number 1). */
typedef struct tt_gdcm_labelseg_input {
    const tt_gdcm_seg_input *id; /* identity, label, codes, colour (no surface) */
    const uint8_t *bits;         /* the frames' pixels packed 8 per byte, first pixel in
                                    the lowest bit, frames back to back */
    size_t rows, columns, frames;
    double pixel_spacing[2];     /* between rows, between columns, mm */
    double slice_thickness;      /* and spacing between slices, mm */
    double orientation[6];       /* Image Orientation (Patient): row and column directions */
    const double *positions;     /* [3 * frames] Image Position (Patient) of each frame */
    const char *dimension_uid;   /* Dimension Organization UID */
    /* the source instance of each frame (Derivation Image), stride TT_GDCM_UID, or NULL */
    const char *frame_sources;
} tt_gdcm_labelseg_input;

int tt_gdcm_write_labelmap_seg(const tt_gdcm_labelseg_input *in, const char *path, char *err,
                               size_t errlen);

/* What tt_gdcm_read_labelmap_seg returns; bits and positions are tt_alloc'ed
 * (the caller's). */
typedef struct tt_gdcm_labelseg_read {
    uint8_t *bits;          /* Pixel Data as stored */
    size_t bytes;
    double *positions;      /* [3 * frames] */
    size_t rows, columns, frames;
    unsigned bits_allocated;
    double pixel_spacing[2], orientation[6];
    char segmentation_type[17];
    char sop_class_uid[TT_GDCM_UID], sop_instance_uid[TT_GDCM_UID];
    char series_uid[TT_GDCM_UID], study_uid[TT_GDCM_UID], frame_of_reference_uid[TT_GDCM_UID];
    char referenced_series_uid[TT_GDCM_UID];
    size_t referenced_instances;
    char label[TT_GDCM_UID];
    char transfer_syntax[TT_GDCM_UID];
} tt_gdcm_labelseg_read;

int tt_gdcm_read_labelmap_seg(tt_context *ctx, const char *path, tt_gdcm_labelseg_read *out,
                              char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
