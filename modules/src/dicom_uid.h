/* Private: DICOM UIDs for objects tubetree creates (dicom_uid.c).
 * Form "2.25.<decimal of a 128-bit number>" (ISO/IEC 9834-8, the UUID arc;
 * at most 44 characters), either random or derived from content so that the
 * same input gives the same UID. */
#ifndef TT_DICOM_UID_H
#define TT_DICOM_UID_H

#include <stddef.h>
#include <stdint.h>

/* A 128-bit content digest (not cryptographic; two mixed 64-bit lanes). */
typedef struct tt_uid_digest {
    uint64_t h[2];
    uint64_t length;
} tt_uid_digest;

void tt_uid_digest_init_(tt_uid_digest *d, const char *purpose);
void tt_uid_digest_add_(tt_uid_digest *d, const void *data, size_t size);
void tt_uid_digest_add_string_(tt_uid_digest *d, const char *s); /* with its NUL */
/* The UID of the digest so far (d is not changed; more can be added). */
void tt_uid_from_digest_(const tt_uid_digest *d, char out[65]);
/* A fresh random UID (/dev/urandom; clock, pid and a counter where absent). */
void tt_uid_random_(char out[65]);

#endif
