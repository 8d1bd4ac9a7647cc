/* Private: turning a set of DICOM files into one regular CT volume
 * (dicom_series.c): grouping into series, choosing one, ordering slices,
 * checking the geometry, resampling irregular stacks in physical space. */
#ifndef TT_DICOM_SERIES_H
#define TT_DICOM_SERIES_H

#include "tubetree/extraction.h"

/* Read the series among paths[n] (file names, sorted) chosen by opt.
 * `label` names the input in messages (the directory).  When only_file is
 * non-NULL, the series that file belongs to is taken. */
tt_status tt_dicom_read_(tt_context *ctx, const char *label, const char *const *paths, size_t n,
                         const char *only_file, const tt_read_options *opt, tt_volume *out);

#endif
