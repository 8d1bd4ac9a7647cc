/* DICOM UIDs under 2.25 (see dicom_uid.h). */
#define _POSIX_C_SOURCE 200809L
#include "dicom_uid.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static uint64_t mix64(uint64_t z) /* splitmix64's finalizer */
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void tt_uid_digest_init_(tt_uid_digest *d, const char *purpose)
{
    d->h[0] = 0xcbf29ce484222325ULL; /* FNV offset basis */
    d->h[1] = 0x84222325cbf29ce4ULL;
    d->length = 0;
    tt_uid_digest_add_string_(d, purpose ? purpose : "");
}

void tt_uid_digest_add_(tt_uid_digest *d, const void *data, size_t size)
{
    const unsigned char *p = data;
    uint64_t a = d->h[0], b = d->h[1];
    for (size_t i = 0; i < size; i++) {
        a = (a ^ p[i]) * 0x100000001b3ULL;             /* FNV-1a 64 */
        b = (b ^ p[i] ^ (b >> 29)) * 0x9e3779b97f4a7c15ULL; /* a second, different lane */
    }
    d->h[0] = a;
    d->h[1] = b;
    d->length += size;
}

void tt_uid_digest_add_string_(tt_uid_digest *d, const char *s)
{
    tt_uid_digest_add_(d, s, strlen(s) + 1);
}

/* "2.25." + decimal of hi:lo (long division of four 32-bit limbs by 10). */
static void uid_from_128(uint64_t hi, uint64_t lo, char out[65])
{
    uint32_t limb[4] = {(uint32_t)(hi >> 32), (uint32_t)hi, (uint32_t)(lo >> 32), (uint32_t)lo};
    char digits[48];
    int n = 0;
    for (;;) {
        uint64_t rem = 0;
        int zero = 1;
        for (int i = 0; i < 4; i++) {
            uint64_t cur = (rem << 32) | limb[i];
            limb[i] = (uint32_t)(cur / 10);
            rem = cur % 10;
            zero &= limb[i] == 0;
        }
        digits[n++] = (char)('0' + rem);
        if (zero)
            break;
    }
    memcpy(out, "2.25.", 5);
    for (int i = 0; i < n; i++)
        out[5 + i] = digits[n - 1 - i];
    out[5 + n] = '\0';
}

void tt_uid_from_digest_(const tt_uid_digest *d, char out[65])
{
    uint64_t a = mix64(d->h[0] ^ mix64(d->length));
    uint64_t b = mix64(d->h[1] ^ a);
    uid_from_128(mix64(a ^ b), b, out);
}

void tt_uid_random_(char out[65])
{
    static unsigned counter; /* only makes two UIDs of one clock tick differ */
    unsigned char buf[16];
    FILE *f = fopen("/dev/urandom", "rb");
    size_t got = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f)
        fclose(f);
    if (got == sizeof buf) {
        uint64_t hi = 0, lo = 0;
        for (int i = 0; i < 8; i++) {
            hi = hi << 8 | buf[i];
            lo = lo << 8 | buf[8 + i];
        }
        uid_from_128(hi, lo, out);
        return;
    }
    tt_uid_digest d;
    tt_uid_digest_init_(&d, "tubetree random uid");
    {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        long pid = (long)getpid();
        unsigned c = ++counter;
        tt_uid_digest_add_(&d, &ts, sizeof ts);
        tt_uid_digest_add_(&d, &pid, sizeof pid);
        tt_uid_digest_add_(&d, &c, sizeof c);
    }
    tt_uid_from_digest_(&d, out);
}
