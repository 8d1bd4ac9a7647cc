/* Checks on a NIfTI / NRRD / MetaImage file before ITK reads it: that the
 * file is what its name says (its magic bytes), that the voxel data its
 * header declares is there (before anything is allocated), and ITK's
 * exception text turned into plain words (no source paths, no addresses). */
#define _POSIX_C_SOURCE 200809L
#include "volume_check.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <zlib.h>

#define SUPPORTED TT_VOLUME_FORMATS
/* deflate cannot compress better than about 1032:1 */
#define DEFLATE_MAX_RATIO 1032u
#define HEADER_MAX 65536

static int ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return 0;
    for (size_t i = 0; i < m; ++i)
        if (tolower((unsigned char)s[n - m + i]) != suffix[i])
            return 0;
    return 1;
}

/* What the first bytes say the file is, in words, or NULL if unknown. */
static const char *what_it_is(const unsigned char *b, size_t n)
{
    if (n >= 8 && !memcmp(b, "\x89PNG\r\n\x1a\n", 8))
        return "a PNG image";
    if (n >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff)
        return "a JPEG image";
    if (n >= 4 && (!memcmp(b, "II*\0", 4) || !memcmp(b, "MM\0*", 4)))
        return "a TIFF image";
    if (n >= 132 && !memcmp(b + 128, "DICM", 4))
        return "a DICOM file";
    if (n >= 4 && !memcmp(b, "PK\3\4", 4))
        return "a ZIP archive";
    if (n >= 5 && !memcmp(b, "%PDF-", 5))
        return "a PDF document";
    if (n >= 2 && b[0] == 0x1f && b[1] == 0x8b)
        return "gzip-compressed data";
    if (n >= 4 && !memcmp(b, "NRRD", 4))
        return "a NRRD file";
    if (n >= 348 && !memcmp(b + 344, "n+1", 4))
        return "a NIfTI file";
    return NULL;
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24;
}

static tt_status not_that(tt_context *ctx, const char *path, const char *format,
                          const unsigned char *b, size_t n)
{
    const char *is = what_it_is(b, n);
    return tt_error(ctx, TT_ERR_PARSE, "%s: not a %s file%s%s (%s)", path, format,
                    is ? ": it is " : "", is ? is : "", SUPPORTED);
}

/* ".mha"/".mhd": a text header of "Key = Value" lines. */
static int looks_like_metaimage(const unsigned char *b, size_t n)
{
    size_t i = 0;
    while (i < n && isspace(b[i]))
        i++;
    size_t k = i;
    while (k < n && (isalnum(b[k]) || b[k] == '_'))
        k++;
    while (k < n && (b[k] == ' ' || b[k] == '\t'))
        k++;
    return k > i && k < n && b[k] == '=';
}

tt_status tt_volume_file_sniff_(tt_context *ctx, const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    unsigned char b[540];
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    if (ends_with_ci(path, ".nii.gz") || ends_with_ci(path, ".img.gz")) {
        if (n < 2 || b[0] != 0x1f || b[1] != 0x8b)
            return not_that(ctx, path, "gzip-compressed NIfTI", b, n);
    } else if (ends_with_ci(path, ".nii")) {
        int v1 = n >= 348 && (le32(b) == 348 || be32(b) == 348) &&
                 (!memcmp(b + 344, "n+1", 4) || !memcmp(b + 344, "ni1", 4));
        int v2 = n >= 540 && (le32(b) == 540 || be32(b) == 540) && !memcmp(b + 4, "n+2", 3);
        if (!v1 && !v2)
            return not_that(ctx, path, "NIfTI", b, n);
    } else if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) {
        if (n < 4 || memcmp(b, "NRRD", 4))
            return not_that(ctx, path, "NRRD", b, n);
    } else if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd")) {
        if (!looks_like_metaimage(b, n))
            return not_that(ctx, path, "MetaImage", b, n);
    }
    return TT_OK;
}

/* ---- the voxel data the header declares --------------------------------- */

typedef struct data_place {
    char file[4096];   /* where the voxel data is ("" = unknown: no check) */
    uint64_t offset;   /* where it starts in that file */
    int compressed;    /* deflate / gzip: only the ratio bound is checked */
    int text;          /* ascii values: at least one byte each */
} data_place;

static int file_size(const char *path, uint64_t *size)
{
    struct stat sb;
    if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
        return 0;
    *size = (uint64_t)sb.st_size;
    return 1;
}

/* dir of `path` + name, in out. */
static void beside(const char *path, const char *name, char *out, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (name[0] == '/' || !slash)
        snprintf(out, n, "%s", name);
    else
        snprintf(out, n, "%.*s/%s", (int)(slash - path), path, name);
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1]))
        s[--n] = 0;
    return s;
}

/* Read up to HEADER_MAX bytes of the header (NUL-terminated). */
static size_t read_head(const char *path, char *buf)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, HEADER_MAX, f);
    fclose(f);
    buf[n] = 0;
    return n;
}

/* MetaImage: ElementDataFile (the last key; LOCAL = right after its line),
 * CompressedData, HeaderSize (skip: no check). */
static void metaimage_place(const char *path, char *buf, size_t n, data_place *d)
{
    char *p = buf, *end = buf + n;
    int skip = 0;
    while (p < end) {
        char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl)
            return; /* no complete ElementDataFile line */
        *nl = 0;
        char *eq = strchr(p, '=');
        if (eq) {
            *eq = 0;
            char *key = trim(p), *val = trim(eq + 1);
            if (!strcasecmp(key, "CompressedData"))
                d->compressed = !strcasecmp(val, "True");
            else if (!strcasecmp(key, "HeaderSize"))
                skip = 1;
            else if (!strcasecmp(key, "ElementDataFile")) {
                if (skip || strchr(val, ' ') || strchr(val, '%') || !strcasecmp(val, "LIST"))
                    return; /* slices in several files: ITK checks them */
                if (!strcasecmp(val, "LOCAL")) {
                    snprintf(d->file, sizeof d->file, "%s", path);
                    d->offset = (uint64_t)(nl + 1 - buf);
                } else {
                    beside(path, val, d->file, sizeof d->file);
                }
                return;
            }
        }
        p = nl + 1;
    }
}

/* NRRD: encoding, data file (detached) or the data after the blank line. */
static void nrrd_place(const char *path, char *buf, size_t n, data_place *d)
{
    char *p = buf, *end = buf + n;
    char detached[4096] = "";
    while (p < end) {
        char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl)
            return;
        *nl = 0;
        char *line = p;
        size_t len = strlen(line);
        if (len && line[len - 1] == '\r')
            line[--len] = 0;
        if (len == 0) { /* end of the header */
            if (detached[0])
                beside(path, detached, d->file, sizeof d->file);
            else {
                snprintf(d->file, sizeof d->file, "%s", path);
                d->offset = (uint64_t)(nl + 1 - buf);
            }
            return;
        }
        char *colon = strstr(line, ":");
        if (line[0] != '#' && colon) {
            *colon = 0;
            char *key = trim(line), *val = trim(colon + 1 + (colon[1] == '='));
            if (!strcasecmp(key, "encoding")) {
                if (!strcasecmp(val, "gzip") || !strcasecmp(val, "gz"))
                    d->compressed = 1;
                else if (!strcasecmp(val, "ascii") || !strcasecmp(val, "text") ||
                         !strcasecmp(val, "txt"))
                    d->text = 1;
                else if (strcasecmp(val, "raw"))
                    return; /* bzip2, hex: not checked here */
            } else if (!strcasecmp(key, "data file") || !strcasecmp(key, "datafile")) {
                if (strchr(val, ' ') || strchr(val, '%') || !strncasecmp(val, "LIST", 4))
                    return;
                snprintf(detached, sizeof detached, "%s", val);
            } else if (!strcasecmp(key, "byte skip") || !strcasecmp(key, "line skip")) {
                if (strcmp(val, "0"))
                    return;
            }
        }
        p = nl + 1;
    }
    if (detached[0]) /* a .nhdr may end without a blank line */
        beside(path, detached, d->file, sizeof d->file);
}

/* Bytes the compressed stream (gzip or zlib) at offset of file inflates to,
 * counted up to `enough` (a small buffer: nothing of the size allocated).
 * -1 when it cannot be opened. */
static int64_t inflated_length(const char *file, uint64_t offset, uint64_t enough)
{
    FILE *f = fopen(file, "rb");
    if (!f)
        return -1;
    if (offset && fseeko(f, (off_t)offset, SEEK_SET) != 0) {
        fclose(f);
        return 0;
    }
    unsigned char *in = malloc(1u << 16), *out = malloc(1u << 18);
    z_stream z;
    memset(&z, 0, sizeof z);
    if (!in || !out || inflateInit2(&z, 15 + 32) != Z_OK) { /* 15 + 32: gzip or zlib */
        free(in), free(out), fclose(f);
        return -1;
    }
    uint64_t total = 0;
    int ret = Z_OK;
    while (ret != Z_STREAM_END && total < enough) {
        if (z.avail_in == 0) {
            z.avail_in = (uInt)fread(in, 1, 1u << 16, f);
            z.next_in = in;
            if (z.avail_in == 0)
                break; /* the file ends inside the stream */
        }
        z.next_out = out;
        z.avail_out = 1u << 18;
        ret = inflate(&z, Z_NO_FLUSH);
        total += (1u << 18) - z.avail_out;
        if (ret == Z_STREAM_END && total < enough) { /* gzip members may follow */
            if (z.avail_in == 0 && feof(f))
                break;
            if (inflateReset(&z) != Z_OK)
                break;
            ret = Z_OK;
        } else if (ret != Z_OK && ret != Z_BUF_ERROR) {
            break; /* damaged: what came out so far counts */
        }
    }
    inflateEnd(&z);
    free(in), free(out), fclose(f);
    return (int64_t)total;
}

tt_status tt_volume_file_data_check_(tt_context *ctx, const char *path, uint64_t data_bytes)
{
    if (data_bytes == 0)
        return TT_OK;
    data_place d;
    memset(&d, 0, sizeof d);
    if (ends_with_ci(path, ".nii.gz")) {
        snprintf(d.file, sizeof d.file, "%s", path);
        d.compressed = 1;
    } else if (ends_with_ci(path, ".nii")) {
        unsigned char h[352];
        FILE *f = fopen(path, "rb");
        size_t n = f ? fread(h, 1, sizeof h, f) : 0;
        if (f)
            fclose(f);
        if (n >= 112 && (le32(h) == 348 || be32(h) == 348)) {
            uint32_t bits = le32(h) == 348 ? le32(h + 108) : be32(h + 108);
            float off;
            memcpy(&off, &bits, sizeof off);
            snprintf(d.file, sizeof d.file, "%s", path);
            d.offset = off >= 352 && off < 1e9 ? (uint64_t)off : 352;
        }
    } else if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd") ||
               ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) {
        char *buf = malloc(HEADER_MAX + 1);
        if (!buf)
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
        size_t n = read_head(path, buf);
        if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd"))
            metaimage_place(path, buf, n, &d);
        else
            nrrd_place(path, buf, n, &d);
        free(buf);
    }
    if (!d.file[0])
        return TT_OK;
    uint64_t size = 0;
    if (!file_size(d.file, &size))
        return tt_error(ctx, TT_ERR_IO, "%s: the voxel data file %s named by its header is "
                                        "missing or unreadable",
                        path, d.file);
    uint64_t have = size > d.offset ? size - d.offset : 0;
    if (d.compressed && have >= data_bytes / DEFLATE_MAX_RATIO + 1) {
        /* long enough to hold it: inflate (counting, keeping nothing) to see
         * whether the stream really holds the header's bytes */
        int nii = ends_with_ci(path, ".nii.gz");
        uint64_t want = data_bytes + (nii ? 352 : 0); /* NIfTI-1: the data starts at 352 */
        int64_t got = inflated_length(d.file, d.offset, want);
        if (got >= 0 && (uint64_t)got < want)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: the header declares %llu bytes of voxel data, but its "
                            "compressed data inflates to only %llu (truncated or damaged)",
                            path, (unsigned long long)data_bytes,
                            (unsigned long long)(nii && got > 352 ? got - 352 : nii ? 0 : got));
    }
    uint64_t need = d.compressed ? data_bytes / DEFLATE_MAX_RATIO + 1
                    : d.text     ? data_bytes / 8 + 1 /* >= 1 byte per value of <= 8 bytes */
                                 : data_bytes;
    if (have < need) {
        if (d.compressed)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: the header declares %llu bytes of voxel data, but the file "
                            "holds only %llu compressed bytes after the header: too few for "
                            "any compression (truncated, or a header without its data?)",
                            path, (unsigned long long)data_bytes, (unsigned long long)have);
        return tt_error(ctx, TT_ERR_PARSE,
                        "%s: the header declares %llu bytes of voxel data, but %s holds only "
                        "%llu after the header (truncated, or a header without its data?)",
                        path, (unsigned long long)data_bytes,
                        strcmp(d.file, path) ? d.file : "the file", (unsigned long long)have);
    }
    return TT_OK;
}

/* ---- ITK's exception text in plain words -------------------------------- */

/* 1 when the line is only a source location ("/usr/.../x.cxx:123:",
 * "./Modules/IO/.../itkNiftiImageIO.cxx:1031:"). */
static int source_line(const char *s, size_t n)
{
    while (n && isspace((unsigned char)s[n - 1]))
        n--;
    if (!n || s[n - 1] != ':')
        return 0;
    for (size_t i = 0; i + 4 < n; i++)
        if (!strncmp(s + i, ".cxx:", 5) || !strncmp(s + i, ".cpp:", 5) || !strncmp(s + i, ".h:", 3) ||
            !strncmp(s + i, ".hxx:", 5) || !strncmp(s + i, ".c:", 3))
            return 1;
    return 0;
}

/* Remove "Word(0x1234abcd): " and any other "0x..." address from s. */
static void drop_addresses(char *s)
{
    char *w = s;
    for (char *r = s; *r;) {
        if (r[0] == '(' && r[1] == '0' && (r[2] == 'x' || r[2] == 'X')) {
            char *e = r + 3;
            while (isxdigit((unsigned char)*e))
                e++;
            if (*e == ')') {
                r = e + 1;
                continue;
            }
        }
        if (r[0] == '0' && (r[1] == 'x' || r[1] == 'X') && isxdigit((unsigned char)r[2])) {
            r += 2;
            while (isxdigit((unsigned char)*r))
                r++;
            continue;
        }
        *w++ = *r++;
    }
    *w = 0;
}

static const char *skip_prefix(const char *s, const char *prefix)
{
    size_t n = strlen(prefix);
    return strncmp(s, prefix, n) ? s : s + n;
}

void tt_plain_library_message_(const char *in, char *out, size_t n)
{
    char last[1024] = "", first[1024] = "";
    const char *p = in ? in : "";
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        char line[1024];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), p);
        p += len + (e != NULL);
        if (source_line(line, strlen(line)) || strstr(line, "/usr/"))
            continue;
        drop_addresses(line);
        const char *s = trim(line);
        s = skip_prefix(s, "ITK ERROR: ");
        s = skip_prefix(s, "itk::ERROR: ");
        s = skip_prefix(s, "itk::ExceptionObject: ");
        /* "NiftiImageIO: ...", "[nrrd] _nrrdRead: ..." - the function is no help */
        if (!strncmp(s, "[nrrd] ", 7)) {
            s += 7;
            const char *c = strstr(s, ": ");
            if (c)
                s = c + 2;
        } else {
            const char *c = strstr(s, ": ");
            if (c && c - s < 40 && !memchr(s, ' ', (size_t)(c - s)))
                s = c + 2;
        }
        if (!*s || !strcmp(s, "trouble"))
            continue;
        if (!first[0])
            snprintf(first, sizeof first, "%s", s);
        snprintf(last, sizeof last, "%s", s);
    }
    /* ITK's own sentence first; NRRD's chain ends with the cause */
    if (first[0] && strcmp(first, last) && strstr(in, "[nrrd]"))
        snprintf(out, n, "%s", last);
    else
        snprintf(out, n, "%s", first[0] ? first : "the library could not read it");
}
