/* Checks on a NIfTI / NRRD / MetaImage file before ITK reads it
 * (volume_check.c). */
#ifndef TT_VOLUME_CHECK_H
#define TT_VOLUME_CHECK_H

#include "tubetree/mesher.h"

#include <stddef.h>
#include <stdint.h>

/* The words the messages list the readable inputs with. */
#define TT_VOLUME_FORMATS                                                                  \
    "supported: a DICOM folder or file, NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), "      \
    "MetaImage (.mha, .mhd)"

/* TT_ERR_PARSE naming the file, what it is instead (a PNG image, ...) and
 * the supported formats, when its first bytes are not those of the format
 * its name says. */
tt_status tt_volume_file_sniff_(tt_context *ctx, const char *path);
/* TT_ERR_PARSE (or TT_ERR_IO for a missing detached data file) when the
 * file holds fewer bytes after its header than the data_bytes its header
 * declares (compressed: fewer than any deflate stream of them needs).
 * Only reads the header: call it before allocating the voxels. */
tt_status tt_volume_file_data_check_(tt_context *ctx, const char *path, uint64_t data_bytes);
/* A library's (ITK's) exception text in plain words: no source locations,
 * no addresses, no class prefixes; the most specific line. */
void tt_plain_library_message_(const char *in, char *out, size_t n);

#endif
