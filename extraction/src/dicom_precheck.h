/* Private: a structural check of one DICOM file before GDCM sees it
 * (dicom_precheck.c).
 *
 * Debian builds GDCM with assertions, and GDCM 3.0.21 asserts on malformed
 * input instead of failing: gdcm::Reader::InternalReadCommon answers a
 * ParseException in an explicit little-endian data set (e.g. a value whose
 * declared length runs past the end of the file) by seeking back to the meta
 * header without clearing the stream's fail state, and
 * gdcm::FileMetaInformation::ReadCompat then fails `assert(is.good())`
 * (gdcmFileMetaInformation.cxx:591) and aborts the whole process; the meta
 * header reader asserts on a truncated, undefined-length or SQ element
 * ("Should not happen"), ExplicitDataElement::Read on an undefined length
 * outside SQ/UN/Pixel Data, and the value of every element is allocated at
 * its declared length before it is read (a mutated length asks for GBs).
 *
 * This check rejects every file that would reach one of those paths: it
 * walks the file meta group and the whole data set (sequences, items and
 * encapsulated pixel data, with or without defined lengths, without
 * recursion) and requires every element header and value to lie inside the
 * file and inside its enclosing sequence or item. */
#ifndef TT_DICOM_PRECHECK_H
#define TT_DICOM_PRECHECK_H

#include <stddef.h>

typedef enum tt_dicom_verdict {
    TT_DICOM_SOUND = 0,     /* GDCM may read it */
    TT_DICOM_NOT_DICOM = 1, /* no "DICM" after a 128-byte preamble, empty, unreadable */
    TT_DICOM_CORRUPT = 2    /* a DICOM file whose structure is broken */
} tt_dicom_verdict;

/* Checks the file at path; on anything but TT_DICOM_SOUND, why[whylen]
 * says what is wrong and where (byte offset, element tag), without the path. */
tt_dicom_verdict tt_dicom_precheck_(const char *path, char *why, size_t whylen);

/* The same check on bytes in memory (size bytes of a whole file). */
tt_dicom_verdict tt_dicom_precheck_bytes_(const unsigned char *data, size_t size, char *why,
                                          size_t whylen);

#endif
