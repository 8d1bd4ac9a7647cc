/* A structural walk of a DICOM Part 10 file: preamble, file meta group,
 * data set (see dicom_precheck.h for why).  Reads element headers only (a
 * 64 KB window, values are skipped), one loop with an explicit stack of open
 * sequences and items (bounded depth), so its cost is the number of
 * elements and its memory is constant. */
#define _POSIX_C_SOURCE 200809L
#include "dicom_precheck.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define WINDOW 65536
/* Open sequences + items at once (GDCM reads nested data sets recursively). */
#define MAX_DEPTH 64
#define UNDEFINED 0xFFFFFFFFu

/* The bytes of the file: in memory, or read through a window. */
typedef struct source {
    const unsigned char *mem; /* whole file in memory, or NULL */
    int fd;
    uint64_t size;
    uint64_t wstart;
    size_t wlen;
    unsigned char *win;
} source;

/* n bytes (n <= WINDOW) at off, or NULL when they are not all in the file. */
static const unsigned char *bytes_at(source *s, uint64_t off, size_t n)
{
    if (off > s->size || n > s->size - off)
        return NULL;
    if (s->mem)
        return s->mem + off;
    if (off >= s->wstart && off + n <= s->wstart + s->wlen)
        return s->win + (off - s->wstart);
    size_t want = WINDOW;
    if (s->size - off < want)
        want = (size_t)(s->size - off);
    size_t got = 0;
    while (got < want) {
        ssize_t r = pread(s->fd, s->win + got, want - got, (off_t)(off + got));
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        got += (size_t)r;
    }
    s->wstart = off;
    s->wlen = got;
    return got >= n ? s->win : NULL;
}

static unsigned u16(const unsigned char *p, int big)
{
    return big ? (unsigned)p[0] << 8 | p[1] : (unsigned)p[1] << 8 | p[0];
}

static uint32_t u32(const unsigned char *p, int big)
{
    return big ? (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]
               : (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
}

static tt_dicom_verdict say(char *why, size_t whylen, tt_dicom_verdict v, const char *fmt, ...)
{
    if (why && whylen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(why, whylen, fmt, ap);
        va_end(ap);
    }
    return v;
}

/* The value representations GDCM 3.0.21 knows; *long_form: a 2-byte
 * reserved field and a 4-byte length follow (PS3.5 7.1.2). */
static int known_vr(const unsigned char *p, int *long_form)
{
    static const char all[] = "AEASATCSDADSDTFDFLISLOLTOBODOFOLOVOWPNSHSLSQSSSTSVTMUCUIULUNURUSUTUV";
    static const char longer[] = "OBODOFOLOVOWSQUCUNURUTSVUV";
    for (size_t i = 0; all[i]; i += 2)
        if (p[0] == (unsigned char)all[i] && p[1] == (unsigned char)all[i + 1]) {
            *long_form = 0;
            for (size_t k = 0; longer[k]; k += 2)
                if (p[0] == (unsigned char)longer[k] && p[1] == (unsigned char)longer[k + 1])
                    *long_form = 1;
            return 1;
        }
    return 0;
}

static void vr_text(const unsigned char *p, char out[8])
{
    if (p[0] >= 0x20 && p[0] < 0x7f && p[1] >= 0x20 && p[1] < 0x7f)
        snprintf(out, 8, "%c%c", p[0], p[1]);
    else
        snprintf(out, 8, "%02X%02X", p[0], p[1]);
}

/* Elements GDCM's image reader decodes through gdcm::Attribute<>, which
 * asserts that the VR in the file is the dictionary's (or UN): their VRs
 * here ("US|SS": either).  Found by fuzz_dicom: (0028,1053) with another VR
 * aborted in ImageHelper::GetRescaleInterceptSlopeValue. */
static const struct {
    unsigned group, element;
    const char *vr;
} image_vrs[] = {
    {0x0008, 0x0008, "CS"}, {0x0008, 0x0016, "UI"}, {0x0008, 0x0060, "CS"},
    {0x0018, 0x0050, "DS"}, {0x0018, 0x0088, "DS"}, {0x0018, 0x1120, "DS"},
    {0x0018, 0x1164, "DS"}, {0x0018, 0x6011, "SQ"}, {0x0020, 0x0013, "IS"},
    {0x0020, 0x0032, "DS"}, {0x0020, 0x0037, "DS"}, {0x0020, 0x1041, "DS"},
    {0x0028, 0x0002, "US"}, {0x0028, 0x0004, "CS"}, {0x0028, 0x0006, "US"},
    {0x0028, 0x0008, "IS"}, {0x0028, 0x0009, "AT"}, {0x0028, 0x0010, "US"},
    {0x0028, 0x0011, "US"}, {0x0028, 0x0030, "DS"}, {0x0028, 0x0034, "IS"},
    {0x0028, 0x0100, "US"}, {0x0028, 0x0101, "US"}, {0x0028, 0x0102, "US"},
    {0x0028, 0x0103, "US"}, {0x0028, 0x0106, "US|SS"}, {0x0028, 0x0107, "US|SS"},
    {0x0028, 0x0120, "US|SS"}, {0x0028, 0x1050, "DS"}, {0x0028, 0x1051, "DS"},
    {0x0028, 0x1052, "DS"}, {0x0028, 0x1053, "DS"}, {0x0028, 0x1054, "LO"},
    {0x0028, 0x1101, "US|SS"}, {0x0028, 0x1102, "US|SS"}, {0x0028, 0x1103, "US|SS"},
    {0x0028, 0x1201, "OW"}, {0x0028, 0x1202, "OW"}, {0x0028, 0x1203, "OW"},
    {0x0028, 0x2110, "CS"}, {0x0028, 0x2112, "DS"}, {0x0028, 0x3002, "US|SS"},
    {0x0028, 0x3006, "US|OW"}, {0x7FE0, 0x0010, "OB|OW"},
};

/* 0 when element (g,e) may not carry VR vr[2]; *expected names the VR(s). */
static int image_vr_ok(unsigned g, unsigned e, const unsigned char *vr, const char **expected)
{
    if (vr[0] == 'U' && vr[1] == 'N')
        return 1;
    for (size_t i = 0; i < sizeof image_vrs / sizeof image_vrs[0]; ++i)
        if (image_vrs[i].group == g && image_vrs[i].element == e) {
            *expected = image_vrs[i].vr;
            for (const char *v = image_vrs[i].vr; *v; v += v[2] ? 3 : 2)
                if (vr[0] == (unsigned char)v[0] && vr[1] == (unsigned char)v[1])
                    return 1;
            return 0;
        }
    return 1;
}

/* Bytes of one value of a fixed-size binary VR, 0 for the others. */
static unsigned binary_size(const unsigned char *vr)
{
    static const char two[] = "USSS", four[] = "ULSLFLATOLOF", eight[] = "FDSVUVODOV";
    for (size_t k = 0; two[k]; k += 2)
        if (vr[0] == (unsigned char)two[k] && vr[1] == (unsigned char)two[k + 1])
            return 2;
    for (size_t k = 0; four[k]; k += 2)
        if (vr[0] == (unsigned char)four[k] && vr[1] == (unsigned char)four[k + 1])
            return 4;
    for (size_t k = 0; eight[k]; k += 2)
        if (vr[0] == (unsigned char)eight[k] && vr[1] == (unsigned char)eight[k + 1])
            return 8;
    return 0;
}

enum { DATASET, SEQUENCE, FRAGMENTS };

typedef struct level {
    int kind;
    int undefined;   /* ends with a delimiter, not at `end` */
    int implicit;    /* its elements have no VR (implicit TS, or UN of undefined length) */
    uint64_t end;    /* defined: where it ends; undefined: the limit of its parent */
    unsigned group, element; /* the sequence's tag, for messages */
} level;

/* The meta group (0002,xxxx), explicit VR little endian; *ts receives the
 * transfer syntax UID, *pos the offset of the data set. */
static tt_dicom_verdict walk_meta(source *s, uint64_t *pos, char *ts, size_t tslen, char *why,
                                  size_t whylen)
{
    uint64_t p = 132;
    int elements = 0;
    ts[0] = 0;
    for (;;) {
        const unsigned char *h = bytes_at(s, p, 2);
        if (!h || u16(h, 0) != 0x0002)
            break;
        h = bytes_at(s, p, 8);
        if (!h)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "file meta element header truncated at byte %llu", (unsigned long long)p);
        unsigned el = u16(h + 2, 0);
        int long_form = 0;
        char vr[8];
        vr_text(h + 4, vr);
        if (!known_vr(h + 4, &long_form))
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "file meta element (0002,%04X) at byte %llu has no valid VR ('%s'); the meta "
                       "group must be explicit VR", el, (unsigned long long)p, vr);
        uint64_t len, hdr;
        if (long_form) {
            if (!(h = bytes_at(s, p, 12)))
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "file meta element (0002,%04X) header truncated at byte %llu", el,
                           (unsigned long long)p);
            len = u32(h + 8, 0);
            hdr = 12;
        } else {
            len = u16(h + 6, 0);
            hdr = 8;
        }
        if (vr[0] == 'S' && vr[1] == 'Q')
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "file meta element (0002,%04X) is a sequence (not allowed in the meta group)",
                       el);
        if (len == UNDEFINED)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "file meta element (0002,%04X) has an undefined length", el);
        if (len > s->size - p - hdr)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "file meta element (0002,%04X) at byte %llu declares %llu bytes, past the "
                       "end of the file (%llu bytes)", el, (unsigned long long)p,
                       (unsigned long long)len, (unsigned long long)s->size);
        if (el == 0x0010) {
            if (len == 0 || len >= tslen)
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "transfer syntax UID (0002,0010) has %llu bytes", (unsigned long long)len);
            const unsigned char *v = bytes_at(s, p + hdr, (size_t)len);
            if (!v)
                return say(why, whylen, TT_DICOM_CORRUPT, "cannot read the transfer syntax UID");
            size_t n = (size_t)len;
            while (n && (v[n - 1] == 0 || v[n - 1] == ' '))
                --n;
            for (size_t i = 0; i < n; ++i)
                if (!((v[i] >= '0' && v[i] <= '9') || v[i] == '.'))
                    return say(why, whylen, TT_DICOM_CORRUPT,
                               "transfer syntax UID (0002,0010) is not a UID (byte %zu is 0x%02X)",
                               i, v[i]);
            memcpy(ts, v, n);
            ts[n] = 0;
        }
        p += hdr + len;
        ++elements;
    }
    if (elements == 0)
        return say(why, whylen, TT_DICOM_CORRUPT, "no file meta group (0002,xxxx) after \"DICM\"");
    if (!ts[0])
        return say(why, whylen, TT_DICOM_CORRUPT,
                   "the file meta group has no transfer syntax UID (0002,0010)");
    /* GDCM's meta reader asserts when it cannot read the tag after the group */
    if (s->size - p < 4)
        return say(why, whylen, TT_DICOM_CORRUPT,
                   "the file ends after the file meta group, at byte %llu (truncated: no data set)",
                   (unsigned long long)p);
    *pos = p;
    return TT_DICOM_SOUND;
}

/* The data set from pos to the end of the file. */
static tt_dicom_verdict walk_dataset(source *s, uint64_t pos, int implicit, int big, char *why,
                                     size_t whylen)
{
    level stack[MAX_DEPTH];
    int depth = 1;
    stack[0] = (level){DATASET, 0, implicit, s->size, 0, 0};
    while (depth > 0) {
        level *L = &stack[depth - 1];
        if (!L->undefined && pos == L->end) {
            --depth;
            continue;
        }
        if (L->undefined && pos >= L->end)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "%s of (%04X,%04X) with undefined length is not closed before byte %llu%s",
                       L->kind == DATASET ? "an item" : L->kind == SEQUENCE ? "the sequence"
                                                                            : "the pixel data",
                       L->group, L->element, (unsigned long long)L->end,
                       L->end == s->size ? " (end of file: truncated?)" : "");
        const unsigned char *h = bytes_at(s, pos, 8);
        if (!h || pos + 8 > L->end)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "element header truncated at byte %llu (%llu bytes left%s)",
                       (unsigned long long)pos, (unsigned long long)(L->end - pos),
                       L->end == s->size ? " in the file" : " in its sequence item");
        unsigned g = u16(h, big), e = u16(h + 2, big);
        if (L->kind != DATASET) {
            /* a sequence holds items; encapsulated pixel data holds fragments */
            const char *what = L->kind == SEQUENCE ? "sequence" : "encapsulated pixel data";
            uint32_t len = u32(h + 4, big);
            if (g == 0xFFFE && e == 0xE0DD) {
                if (!L->undefined)
                    return say(why, whylen, TT_DICOM_CORRUPT,
                               "sequence delimiter at byte %llu inside the defined-length %s "
                               "(%04X,%04X)", (unsigned long long)pos, what, L->group, L->element);
                pos += 8;
                --depth;
                continue;
            }
            if (g != 0xFFFE || e != 0xE000)
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "(%04X,%04X) at byte %llu inside the %s (%04X,%04X), where an item "
                           "(FFFE,E000) belongs", g, e, (unsigned long long)pos, what, L->group,
                           L->element);
            pos += 8;
            if (len == UNDEFINED) {
                if (L->kind == FRAGMENTS)
                    return say(why, whylen, TT_DICOM_CORRUPT,
                               "pixel data fragment at byte %llu has an undefined length",
                               (unsigned long long)(pos - 8));
                if (depth == MAX_DEPTH)
                    return say(why, whylen, TT_DICOM_CORRUPT,
                               "sequences nested deeper than %d levels", MAX_DEPTH / 2);
                stack[depth++] = (level){DATASET, 1, L->implicit, L->end, L->group, L->element};
                continue;
            }
            if (len > L->end - pos)
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "item at byte %llu of (%04X,%04X) declares %lu bytes, past the end of "
                           "its %s", (unsigned long long)(pos - 8), L->group, L->element,
                           (unsigned long)len, L->end == s->size ? "file (truncated?)" : "sequence");
            if (L->kind == FRAGMENTS) {
                pos += len;
                continue;
            }
            if (depth == MAX_DEPTH)
                return say(why, whylen, TT_DICOM_CORRUPT, "sequences nested deeper than %d levels",
                           MAX_DEPTH / 2);
            stack[depth++] = (level){DATASET, 0, L->implicit, pos + len, L->group, L->element};
            continue;
        }
        /* a data set holds data elements */
        if (g == 0xFFFE && e == 0xE00D) {
            if (!L->undefined)
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "item delimiter at byte %llu outside an item of undefined length",
                           (unsigned long long)pos);
            pos += 8;
            --depth;
            continue;
        }
        if (g == 0xFFFE || g == 0xFEFF)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "%s(%04X,%04X) at byte %llu where a data element belongs",
                       g == 0xFEFF ? "byte-swapped item tag " : "item tag ", g, e,
                       (unsigned long long)pos);
        uint64_t len, hdr = 8;
        int is_sq = 0, is_un = 0, is_ob_ow = 0;
        unsigned vsize = 0;
        char vr[8] = "--";
        if (L->implicit) {
            len = u32(h + 4, big);
        } else {
            int long_form = 0;
            vr_text(h + 4, vr);
            if (!known_vr(h + 4, &long_form))
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "element (%04X,%04X) at byte %llu has no valid VR ('%s')", g, e,
                           (unsigned long long)pos, vr);
            const char *expected = "";
            if (!image_vr_ok(g, e, h + 4, &expected))
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "element (%04X,%04X) at byte %llu has VR %s, not %s", g, e,
                           (unsigned long long)pos, vr, expected);
            vsize = binary_size(h + 4);
            is_sq = h[4] == 'S' && h[5] == 'Q';
            is_un = h[4] == 'U' && h[5] == 'N';
            is_ob_ow = h[4] == 'O' && (h[5] == 'B' || h[5] == 'W');
            if (long_form) {
                if (!(h = bytes_at(s, pos, 12)) || pos + 12 > L->end)
                    return say(why, whylen, TT_DICOM_CORRUPT,
                               "element (%04X,%04X) header truncated at byte %llu", g, e,
                               (unsigned long long)pos);
                len = u32(h + 8, big);
                hdr = 12;
            } else {
                len = u16(h + 6, big);
            }
        }
        int pixel_data = g == 0x7FE0 && e == 0x0010;
        uint64_t start = pos;
        pos += hdr;
        if (len == UNDEFINED) {
            int kind;
            int inner_implicit = L->implicit;
            if (L->implicit)
                kind = pixel_data ? FRAGMENTS : SEQUENCE;
            else if (is_sq && !pixel_data)
                kind = SEQUENCE;
            else if (is_un && !pixel_data) {
                kind = SEQUENCE; /* CP-246: an unknown sequence, items in implicit VR */
                inner_implicit = 1;
            } else if (is_ob_ow && pixel_data)
                kind = FRAGMENTS;
            else
                return say(why, whylen, TT_DICOM_CORRUPT,
                           "element (%04X,%04X) VR %s at byte %llu has an undefined length (only "
                           "sequences and encapsulated pixel data may)", g, e, vr,
                           (unsigned long long)start);
            if (depth == MAX_DEPTH)
                return say(why, whylen, TT_DICOM_CORRUPT, "sequences nested deeper than %d levels",
                           MAX_DEPTH / 2);
            stack[depth++] = (level){kind, 1, inner_implicit, L->end, g, e};
            continue;
        }
        if (len > L->end - pos)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "element (%04X,%04X) VR %s at byte %llu declares %llu bytes, but only %llu "
                       "are left in its %s", g, e, vr, (unsigned long long)start,
                       (unsigned long long)len, (unsigned long long)(L->end - pos),
                       L->end == s->size ? "file (truncated?)" : "sequence item");
        if (vsize > 1 && len % vsize != 0)
            return say(why, whylen, TT_DICOM_CORRUPT,
                       "element (%04X,%04X) VR %s at byte %llu has %llu bytes, not a multiple of %u",
                       g, e, vr, (unsigned long long)start, (unsigned long long)len, vsize);
        if (is_sq && pixel_data)
            return say(why, whylen, TT_DICOM_CORRUPT, "pixel data (7FE0,0010) has VR SQ");
        int nested = is_sq;
        if (L->implicit && len >= 8) {
            /* implicit VR: a defined-length value that starts with an item is a sequence */
            const unsigned char *v = bytes_at(s, pos, 4);
            nested = v && u16(v, big) == 0xFFFE && u16(v + 2, big) == 0xE000;
        }
        if (nested && len > 0) {
            if (depth == MAX_DEPTH)
                return say(why, whylen, TT_DICOM_CORRUPT, "sequences nested deeper than %d levels",
                           MAX_DEPTH / 2);
            stack[depth++] = (level){SEQUENCE, 0, L->implicit, pos + len, g, e};
            continue;
        }
        pos += len;
    }
    return TT_DICOM_SOUND;
}

static tt_dicom_verdict check(source *s, char *why, size_t whylen)
{
    if (s->size == 0)
        return say(why, whylen, TT_DICOM_NOT_DICOM, "empty file");
    if (s->size < 132)
        return say(why, whylen, TT_DICOM_NOT_DICOM, "too short for DICOM (%llu bytes)",
                   (unsigned long long)s->size);
    const unsigned char *m = bytes_at(s, 128, 4);
    if (!m)
        return say(why, whylen, TT_DICOM_NOT_DICOM, "cannot be read");
    if (memcmp(m, "DICM", 4) != 0)
        return say(why, whylen, TT_DICOM_NOT_DICOM,
                   "not a DICOM file (no \"DICM\" after a 128-byte preamble)");
    char ts[72];
    uint64_t pos = 0;
    tt_dicom_verdict v = walk_meta(s, &pos, ts, sizeof ts, why, whylen);
    if (v != TT_DICOM_SOUND)
        return v;
    if (strcmp(ts, "1.2.840.10008.1.2.1.99") == 0)
        /* the data set is a deflate stream this walk cannot check, and GDCM
         * asserts on corrupt ones: refused (rare for CT) */
        return say(why, whylen, TT_DICOM_CORRUPT,
                   "deflated explicit VR little endian (1.2.840.10008.1.2.1.99) is not supported; "
                   "convert the files first (e.g. dcmconv +te in out)");
    int implicit = strcmp(ts, "1.2.840.10008.1.2") == 0;
    int big = strcmp(ts, "1.2.840.10008.1.2.2") == 0;
    return walk_dataset(s, pos, implicit, big, why, whylen);
}

tt_dicom_verdict tt_dicom_precheck_bytes_(const unsigned char *data, size_t size, char *why,
                                          size_t whylen)
{
    source s = {data, -1, size, 0, 0, NULL};
    if (why && whylen)
        why[0] = 0;
    return check(&s, why, whylen);
}

tt_dicom_verdict tt_dicom_precheck_(const char *path, char *why, size_t whylen)
{
    if (why && whylen)
        why[0] = 0;
    int fd = open(path, O_RDONLY);
    if (fd < 0)
        return say(why, whylen, TT_DICOM_NOT_DICOM, "cannot be read (%s)", strerror(errno));
    struct stat sb;
    if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
        close(fd);
        return say(why, whylen, TT_DICOM_NOT_DICOM, "not a regular file");
    }
    source s = {NULL, fd, (uint64_t)sb.st_size, 0, 0, malloc(WINDOW)};
    tt_dicom_verdict v = s.win ? check(&s, why, whylen)
                               : say(why, whylen, TT_DICOM_NOT_DICOM, "out of memory");
    free(s.win);
    close(fd);
    return v;
}
