/*
 * Thin extern "C" adapter to ITK's standard image filters used by vessel
 * extraction (itk_filters.cxx).  Plain buffers, no ITK types: a grid is
 * dim[3] voxels, x fastest, with spacing[3] mm; orientation and origin do not
 * matter for these filters (they are rotation invariant), so callers pass a
 * crop of their volume and keep its geometry themselves.
 *
 * Every function returns 0 on success, or -1 with a message in err[errlen]
 * (ITK's exception text) — the caller turns it into a tt_error.
 */
#ifndef TT_ITK_FILTERS_H
#define TT_ITK_FILTERS_H

#include <stddef.h>

/* Returned instead of -1 when the library ran out of memory (std::bad_alloc):
 * the caller reports TT_ERR_NOMEM. */
#ifndef TT_ADAPTER_NOMEM
#define TT_ADAPTER_NOMEM (-2)
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef struct tt_itk_vesselness_params {
    double sigma_min_mm, sigma_max_mm; /* Gaussian scales (mm) */
    unsigned steps;                    /* number of scales, logarithmic */
    double alpha, beta, gamma;         /* Frangi's parameters (ITK names) */
    int threads;                       /* 0 = ITK's default */
} tt_itk_vesselness_params;

/* Multi-scale Hessian objectness for bright tubes (object dimension 1):
 * measure[n] >= 0, best_sigma[n] the sigma (mm) that gave it (may be NULL). */
int tt_itk_vesselness(const float *image, const size_t dim[3], const double spacing[3],
                      const tt_itk_vesselness_params *p, float *measure, float *best_sigma,
                      char *err, size_t errlen);

/* Signed Maurer distance (mm, spacing-aware) of mask != 0: positive inside,
 * negative outside, measured between voxel centres to the object's boundary
 * voxels (so boundary voxels inside are 0). */
int tt_itk_signed_distance(const unsigned char *mask, const size_t dim[3],
                           const double spacing[3], int threads, float *dist,
                           char *err, size_t errlen);

/* Recursive Gaussian smoothing with sigma in mm (out may equal in). */
int tt_itk_gaussian(const float *in, const size_t dim[3], const double spacing[3],
                    double sigma_mm, int threads, float *out, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
