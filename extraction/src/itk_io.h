/*
 * Thin extern "C" adapter to ITK's image file IO and GDCM (itk_io.cxx): no
 * own logic, plain C structs and buffers.  The decisions (which series, the
 * geometry, resampling, rescale, UIDs) are made in C (read.c,
 * dicom_series.c, dicom_write.c).
 *
 * Every function returns 0 on success, or -1 with a message in err[errlen]
 * (ITK's or GDCM's text) — the caller turns it into a tt_error naming the file.
 */
#ifndef TT_ITK_IO_H
#define TT_ITK_IO_H

#include <stddef.h>

/* Returned instead of -1 when the library ran out of memory (std::bad_alloc):
 * the caller reports TT_ERR_NOMEM. */
#ifndef TT_ADAPTER_NOMEM
#define TT_ADAPTER_NOMEM (-2)
#endif
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The header of one DICOM file, as gdcm::Scanner sees it.  Strings are
 * trimmed of padding, "" when absent; has_* say whether a value was there. */
typedef struct tt_itk_dicom_header {
    int parsed; /* 0: not a DICOM file GDCM could parse (other fields zero) */
    char sop_class_uid[65], sop_instance_uid[65];
    char study_uid[65], series_uid[65], frame_uid[65];
    char modality[17], image_type[65];
    char patient_name[325], patient_id[65], patient_birth_date[9], patient_sex[17];
    char study_date[9], study_time[17], study_description[65], study_id[17];
    char series_description[65], series_number[13], manufacturer[65];
    char transfer_syntax[65];
    int has_ipp, has_iop, has_spacing, has_rescale;
    double ipp[3], iop[6];
    double pixel_spacing[2]; /* DICOM order: between rows (y), between columns (x) */
    double slope, intercept;  /* 1, 0 when absent */
    double gantry_tilt;
    unsigned rows, cols, frames, samples, bits_allocated, pixel_representation;
    long instance_number, acquisition_number, echo_number; /* 0 when absent */
    double slice_thickness;                                 /* 0 when absent */
} tt_itk_dicom_header;

/* Scan the headers of n files (gdcm::Scanner, stops before the pixel data). */
int tt_itk_dicom_scan(const char *const *paths, size_t n, tt_itk_dicom_header *out,
                      char *err, size_t errlen);

/* Decode the pixels of one single-frame, one-sample DICOM file into
 * out[cols * rows] (x fastest) as stored values (no rescale); fails when the
 * file does not hold exactly cols x rows pixels. */
int tt_itk_dicom_read_pixels(const char *path, unsigned cols, unsigned rows, float *out,
                             char *err, size_t errlen);

/* One CT slice to write (tt_itk_dicom_write_slice). */
typedef struct tt_itk_dicom_slice {
    unsigned cols, rows;
    const int16_t *pixels; /* [cols * rows], x fastest */
    double ipp[3], iop[6];
    double pixel_spacing[2]; /* DICOM order: rows (y), columns (x) */
    double slice_thickness, slice_location;
    double slope, intercept;
    long instance_number;
    const char *sop_class_uid, *sop_instance_uid, *study_uid, *series_uid, *frame_uid;
    const char *modality, *patient_name, *patient_id, *study_date, *study_time, *study_id;
    const char *series_description, *series_number, *manufacturer;
} tt_itk_dicom_slice;

/* Write one slice as an explicit-VR little-endian DICOM file at path. */
int tt_itk_dicom_write_slice(const char *path, const tt_itk_dicom_slice *s, char *err,
                             size_t errlen);

/* A NIfTI/NRRD/MHA/... file's geometry (LPS, ITK's physical space) without
 * reading the voxels; components = values per voxel. */
int tt_itk_image_info(const char *path, size_t dim[3], double origin[3], double spacing[3],
                      double direction[9], unsigned *components, uint64_t *data_bytes,
                      char *err, size_t errlen);
/* (data_bytes: the size of the voxel data as stored, uncompressed.) */
/* Read the voxels as float into out[dim[0]*dim[1]*dim[2]] (dims must match). */
int tt_itk_image_read(const char *path, const size_t dim[3], float *out, char *err,
                      size_t errlen);
/* Write a float volume; the format follows path's extension. */
int tt_itk_image_write(const char *path, const float *data, const size_t dim[3],
                       const double origin[3], const double spacing[3],
                       const double direction[9], char *err, size_t errlen);
/* The same for a uint8 label map. */
int tt_itk_label_write(const char *path, const uint8_t *data, const size_t dim[3],
                       const double origin[3], const double spacing[3],
                       const double direction[9], char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
