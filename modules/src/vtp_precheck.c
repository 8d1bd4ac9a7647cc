/* The XML tags of a .vtp file up to its appended data, read in chunks (the
 * data between tags is skipped), to bound what VTK's reader will allocate
 * (see vtp_precheck.h). */
#define _POSIX_C_SOURCE 200809L
#include "vtp_precheck.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#define TAG_MAX 4096
#define COUNT_MAX ((uint64_t)1 << 60)
#define APPENDED_MAX 4096

typedef struct scan {
    uint64_t ratio;         /* largest expansion of the compressor; 1 = none */
    uint64_t points, cells; /* summed over the pieces */
    uint64_t need;          /* least bytes of data the counts take, uncompressed */
    uint64_t piece_points;  /* of the current piece, before its Points array */
    int in_points;          /* inside <Points>, its array not seen yet */
    int pieces;
    int header64;           /* header_type="UInt64" */
    int big;                /* byte_order="BigEndian" */
    int raw, base64;        /* <AppendedData encoding="raw"> or "base64" */
    size_t appended;        /* DataArrays with format="appended" ... */
    uint64_t offset[APPENDED_MAX]; /* ... and their offsets */
    size_t inlined;         /* DataArrays with format="binary" (inline base64) ... */
    uint64_t inl_at[APPENDED_MAX], inl_end[APPENDED_MAX]; /* ... their text's file range */
    int inl_state;          /* 1: such a tag just ended, 2: inside its text */
} scan;

/* The value of attribute `name` in tag text t (out[len]); 0 when absent. */
static int attribute(const char *t, const char *name, char *out, size_t len)
{
    size_t n = strlen(name);
    for (const char *p = strstr(t, name); p; p = strstr(p + 1, name)) {
        if (p == t || !(p[-1] == ' ' || p[-1] == '\t' || p[-1] == '\n' || p[-1] == '\r'))
            continue;
        const char *q = p + n;
        while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r')
            ++q;
        if (*q != '=')
            continue;
        ++q;
        while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r')
            ++q;
        char quote = *q;
        if (quote != '"' && quote != '\'')
            continue;
        const char *end = strchr(q + 1, quote);
        if (!end)
            return 0;
        size_t k = (size_t)(end - q - 1);
        if (k >= len)
            k = len - 1;
        memcpy(out, q + 1, k);
        out[k] = 0;
        return 1;
    }
    return 0;
}

/* A count attribute: absent = 0; -1 when it is not a non-negative integer. */
static int count(const char *t, const char *name, uint64_t *v)
{
    char s[64];
    *v = 0;
    if (!attribute(t, name, s, sizeof s))
        return 0;
    const char *p = s;
    while (*p == ' ')
        ++p;
    if (!(*p >= '0' && *p <= '9'))
        return -1;
    uint64_t x = 0;
    for (; *p >= '0' && *p <= '9'; ++p)
        x = x > COUNT_MAX ? x : x * 10 + (uint64_t)(*p - '0');
    while (*p == ' ')
        ++p;
    if (*p)
        return -1;
    *v = x > COUNT_MAX ? COUNT_MAX : x;
    return 0;
}

static uint64_t sat_add(uint64_t a, uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
static uint64_t sat_mul(uint64_t a, uint64_t b) { return b && a > UINT64_MAX / b ? UINT64_MAX : a * b; }

/* Bytes of one value of a DataArray: its type's size, 1 for ascii text. */
static uint64_t value_bytes(const char *t)
{
    char fmt[32], type[32];
    if (attribute(t, "format", fmt, sizeof fmt) && strcmp(fmt, "ascii") == 0)
        return 1;
    if (!attribute(t, "type", type, sizeof type))
        return 1;
    if (strstr(type, "64"))
        return 8;
    if (strstr(type, "32"))
        return 4;
    if (strstr(type, "16"))
        return 2;
    return 1;
}

/* One tag's text (after '<', before '>'); *stop when the appended data starts. */
static tt_status tag(tt_context *ctx, const char *path, scan *s, const char *t, int *stop)
{
    char name[32];
    size_t n = 0;
    while (t[n] && t[n] != ' ' && t[n] != '\t' && t[n] != '\n' && t[n] != '\r' && t[n] != '/' &&
           n + 1 < sizeof name) {
        name[n] = t[n];
        ++n;
    }
    name[n] = 0;
    if (strcmp(name, "AppendedData") == 0) {
        char enc[32];
        int has = attribute(t, "encoding", enc, sizeof enc);
        s->raw = has && strcmp(enc, "raw") == 0;
        s->base64 = !s->raw; /* VTK decodes any other encoding as base64 */
        *stop = 1;
        return TT_OK;
    }
    if (strcmp(name, "VTKFile") == 0) {
        char c[64];
        if (attribute(t, "compressor", c, sizeof c) && c[0])
            s->ratio = strstr(c, "ZLib") ? 1100 : strstr(c, "LZ4") ? 300 : 10000;
        s->header64 = attribute(t, "header_type", c, sizeof c) && strcmp(c, "UInt64") == 0;
        s->big = attribute(t, "byte_order", c, sizeof c) && strcmp(c, "BigEndian") == 0;
    } else if (strcmp(name, "Piece") == 0) {
        static const char *const cells[] = {"NumberOfVerts", "NumberOfLines", "NumberOfStrips",
                                            "NumberOfPolys", "NumberOfCells"};
        uint64_t np;
        if (count(t, "NumberOfPoints", &np))
            return tt_error(ctx, TT_ERR_PARSE, "%s: Piece attribute NumberOfPoints is not a count",
                            path);
        s->need = sat_add(s->need, sat_mul(s->piece_points, 3)); /* previous piece, no array */
        s->piece_points = np;
        s->points = sat_add(s->points, np);
        for (size_t i = 0; i < sizeof cells / sizeof cells[0]; ++i) {
            uint64_t nc;
            if (count(t, cells[i], &nc))
                return tt_error(ctx, TT_ERR_PARSE, "%s: Piece attribute %s is not a count", path,
                                cells[i]);
            s->cells = sat_add(s->cells, nc);
            s->need = sat_add(s->need, nc); /* one offset each, at least a byte */
        }
        s->pieces++;
    } else if (strcmp(name, "Points") == 0) {
        s->in_points = 1;
    }
    if (strcmp(name, "DataArray") == 0) {
        char fmt[32];
        uint64_t off;
        char o[8];
        int has_fmt = attribute(t, "format", fmt, sizeof fmt);
        /* VTK reads an array of any other format from its offset too, as
         * appended, unchecked: refused */
        if (has_fmt && strcmp(fmt, "ascii") != 0 && strcmp(fmt, "binary") != 0 &&
            strcmp(fmt, "appended") != 0)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: a DataArray's format \"%s\" is not ascii, binary or appended "
                            "(a damaged file)", path, fmt);
        /* VTK reads an array without a format from its offset, as appended */
        if ((has_fmt && strcmp(fmt, "appended") == 0) ||
            (!has_fmt && attribute(t, "offset", o, sizeof o))) {
            if (count(t, "offset", &off))
                return tt_error(ctx, TT_ERR_PARSE, "%s: DataArray attribute offset is not a count",
                                path);
            if (s->appended < APPENDED_MAX)
                s->offset[s->appended++] = off;
            else
                return tt_error(ctx, TT_ERR_PARSE, "%s: more than %d appended DataArrays", path,
                                APPENDED_MAX);
        } else if (has_fmt && strcmp(fmt, "binary") == 0 &&
                   t[strlen(t) - 1] != '/') {
            if (s->inlined >= APPENDED_MAX)
                return tt_error(ctx, TT_ERR_PARSE, "%s: more than %d binary DataArrays", path,
                                APPENDED_MAX);
            s->inl_state = 1; /* the scanner records where its text starts and ends */
        }
    }
    if (strcmp(name, "DataArray") == 0 && s->in_points) {
        s->in_points = 0;
        char nc[32];
        if (s->piece_points > 0 &&
            (!attribute(t, "NumberOfComponents", nc, sizeof nc) || strcmp(nc, "3") != 0))
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: the Points DataArray does not declare NumberOfComponents=\"3\"",
                            path);
        s->need = sat_add(s->need, sat_mul(sat_mul(s->piece_points, 3), value_bytes(t)));
        s->piece_points = 0;
    }
    return TT_OK;
}

static int sextet(int c)
{
    return c >= 'A' && c <= 'Z' ? c - 'A' : c >= 'a' && c <= 'z' ? c - 'a' + 26
         : c >= '0' && c <= '9' ? c - '0' + 52 : c == '+' ? 62 : c == '/' ? 63 : -1;
}

/* n bytes at byte offset `at` of the header that starts at file offset
 * `start` (raw, or base64: the header is one base64 block there). */
static int header_bytes(FILE *f, uint64_t start, uint64_t at, int b64, unsigned char *out, size_t n)
{
    if (!b64)
        return fseeko(f, (off_t)(start + at), SEEK_SET) == 0 && fread(out, 1, n, f) == n;
    uint64_t q = at / 3; /* decode the groups of 4 characters that hold the bytes */
    size_t skip = (size_t)(at % 3), groups = (skip + n + 2) / 3, k = 0;
    unsigned char c[4 * 4];
    if (groups > 4 || fseeko(f, (off_t)(start + 4 * q), SEEK_SET) != 0 ||
        fread(c, 1, 4 * groups, f) != 4 * groups)
        return 0;
    unsigned char d[12];
    for (size_t g = 0; g < groups; ++g) {
        int v[4];
        for (int i = 0; i < 4; ++i)
            v[i] = c[4 * g + i] == '=' ? 0 : sextet(c[4 * g + i]);
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[3] < 0)
            return 0;
        d[k++] = (unsigned char)(v[0] << 2 | v[1] >> 4);
        d[k++] = (unsigned char)((v[1] & 15) << 4 | v[2] >> 2);
        d[k++] = (unsigned char)((v[2] & 3) << 6 | v[3]);
    }
    memcpy(out, d + skip, n);
    return 1;
}

/* Header integer `index` of the appended array whose header starts at
 * `start`, in the file's byte order. */
static int header_int(FILE *f, uint64_t start, uint64_t index, int wide, int b64, int big,
                      uint64_t *v)
{
    unsigned char b[8];
    size_t n = wide ? 8 : 4;
    if (!header_bytes(f, start, index * n, b64, b, n))
        return 0;
    *v = 0;
    for (size_t k = 0; k < n; ++k)
        *v = *v << 8 | b[big ? k : n - 1 - k];
    return 1;
}

/* Slack on a compressed block's expansion: a block this small may be
 * stored with its compressor's framing larger than the data. */
#define BLOCK_SLACK 1024

/* The header in front of one binary array, raw or base64, whose header
 * starts at file offset `at` and whose bytes must end by `end` (the file's
 * end for appended data, the element's end for inline data).  VTK reads its
 * sizes, and allocates from them, before the data: a byte count, or for
 * compressed data the block count, the block size, the last block's size
 * and each block's compressed size.  Every block must lie inside the
 * region (its offset is the sum of the sizes before it), and each block may
 * expand at most by the compressor's ratio.  `what` names the array. */
static tt_status check_array(tt_context *ctx, const char *path, const scan *s, FILE *f,
                             uint64_t at, uint64_t end, int b64, const char *what)
{
    const int w = s->header64;
    const uint64_t hs = w ? 8 : 4;
    uint64_t v = 0;
    /* file bytes taken by k bytes of header or data */
#define ENCODED(k) (b64 ? sat_mul(((k) + 2) / 3, 4) : (k))
    if (at > end || !header_int(f, at, 0, w, b64, s->big, &v))
        return tt_error(ctx, TT_ERR_PARSE, "%s: %s starts past the end of its data", path, what);
    if (s->ratio == 1) {
        if (ENCODED(sat_add(hs, v)) > end - at)
            return tt_error(ctx, TT_ERR_PARSE, "%s: %s declares %llu bytes, past the end of its "
                            "data", path, what, (unsigned long long)v);
        return TT_OK;
    }
    uint64_t blocks = v, block = 0, last = 0, packed = 0;
    if (blocks > (end - at) / hs || !header_int(f, at, 1, w, b64, s->big, &block) ||
        !header_int(f, at, 2, w, b64, s->big, &last))
        return tt_error(ctx, TT_ERR_PARSE, "%s: %s declares %llu compressed blocks, more than its "
                        "data holds", path, what, (unsigned long long)blocks);
    /* VTK divides by the block size, and with no blocks it takes
     * 0 - block + last as the size and reads block 0 of an empty table */
    if ((blocks && block == 0) || last > block || (blocks == 0 && last != 0))
        return tt_error(ctx, TT_ERR_PARSE, "%s: %s has a corrupt compression header (%llu blocks "
                        "of %llu bytes, the last of %llu bytes)", path, what,
                        (unsigned long long)blocks, (unsigned long long)block,
                        (unsigned long long)last);
    for (uint64_t b = 0; b < blocks; ++b) {
        uint64_t c = 0;
        if (!header_int(f, at, 3 + b, w, b64, s->big, &c))
            return tt_error(ctx, TT_ERR_PARSE, "%s: %s: its block sizes run past the end of the "
                            "file", path, what);
        uint64_t inflated = b + 1 == blocks && last ? last : block;
        if (inflated > sat_add(sat_mul(c, s->ratio), BLOCK_SLACK))
            return tt_error(ctx, TT_ERR_PARSE, "%s: %s: compressed block %llu of %llu bytes "
                            "declares %llu bytes inflated, more than the compressor can produce "
                            "(corrupt header)", path, what, (unsigned long long)b,
                            (unsigned long long)c, (unsigned long long)inflated);
        packed = sat_add(packed, c);
    }
    uint64_t start = sat_add(at, ENCODED((3 + blocks) * hs));
    if (start > end || ENCODED(packed) > end - start)
        return tt_error(ctx, TT_ERR_PARSE, "%s: %s declares %llu compressed blocks of %llu bytes "
                        "in all, past the end of its data (corrupt header or offset)", path, what,
                        (unsigned long long)blocks, (unsigned long long)packed);
#undef ENCODED
    return TT_OK;
}

/* Every appended array (data: the file offset after the '_') and every
 * inline binary array (base64 text after leading white space). */
static tt_status check_arrays(tt_context *ctx, const char *path, const scan *s, FILE *f,
                              uint64_t data, uint64_t size)
{
    char what[96];
    for (size_t a = 0; a < s->appended; ++a) {
        snprintf(what, sizeof what, "appended DataArray %zu (offset %llu)", a,
                 (unsigned long long)s->offset[a]);
        tt_status st = check_array(ctx, path, s, f, sat_add(data, s->offset[a]), size, s->base64,
                                   what);
        if (st)
            return st;
    }
    for (size_t a = 0; a < s->inlined; ++a) {
        uint64_t at = s->inl_at[a];
        int c = 0;
        if (fseeko(f, (off_t)at, SEEK_SET) != 0)
            return tt_error(ctx, TT_ERR_IO, "%s: cannot read", path);
        while (at < s->inl_end[a] && (c = fgetc(f)) != EOF &&
               (c == ' ' || c == '\t' || c == '\n' || c == '\r'))
            ++at;
        if (at == s->inl_end[a])
            continue; /* no data: VTK reports the array as unreadable */
        snprintf(what, sizeof what, "binary DataArray %zu (at byte %llu)", a,
                 (unsigned long long)at);
        tt_status st = check_array(ctx, path, s, f, at, s->inl_end[a], 1, what);
        if (st)
            return st;
    }
    return TT_OK;
}

tt_status tt_vtp_precheck_(tt_context *ctx, const char *path, uint64_t max_points,
                           uint64_t max_cells, const char *limit_name)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open for reading", path);
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0) {
        fclose(f);
        return tt_error(ctx, TT_ERR_IO, "%s: cannot read its size", path);
    }
    uint64_t size = (uint64_t)sb.st_size;
    static const scan zero;
    scan s = zero;
    s.ratio = 1;
    char buf[65536], t[TAG_MAX + 1];
    uint64_t base = 0, tag_end = 0;
    size_t tl = 0;
    int inside = 0, overlong = 0, stop = 0;
    tt_status st = TT_OK;
    size_t got;
    while (!stop && !st && (got = fread(buf, 1, sizeof buf, f)) > 0) {
        for (size_t i = 0; i < got && !stop && !st; ++i) {
            char c = buf[i];
            if (!inside) {
                if (c == '<' && s.inl_state == 2) {
                    s.inl_end[s.inlined++] = base + i;
                    s.inl_state = 0;
                }
                if (c == '<') {
                    inside = 1;
                    tl = 0;
                    overlong = 0;
                }
                continue;
            }
            if (c != '>') {
                if (tl < TAG_MAX)
                    t[tl++] = c ? c : ' ';
                else
                    overlong = 1;
                continue;
            }
            inside = 0;
            t[tl] = 0;
            if (overlong || t[0] == '/' || t[0] == '?' || t[0] == '!') {
                if (strncmp(t, "/Points", 7) == 0)
                    s.in_points = 0;
                continue;
            }
            s.inl_state = 0; /* an inline array's text ends at the next tag */
            st = tag(ctx, path, &s, t, &stop);
            tag_end = base + i + 1;
            if (s.inl_state == 1) {
                s.inl_at[s.inlined] = tag_end;
                s.inl_state = 2;
            }
        }
        base += got;
    }
    if (s.inl_state == 2) /* text up to the end of the file */
        s.inl_end[s.inlined++] = size;
    uint64_t data = size; /* appended arrays without <AppendedData>: VTK fails to read them */
    if (!st && stop && (s.raw || s.base64) && s.appended) {
        /* the raw data starts after the '_' that follows <AppendedData ...> */
        char pad[256];
        size_t n = fseeko(f, (off_t)tag_end, SEEK_SET) == 0 ? fread(pad, 1, sizeof pad, f) : 0;
        const char *u = memchr(pad, '_', n);
        if (!u)
            st = tt_error(ctx, TT_ERR_PARSE, "%s: no '_' at the start of the appended data", path);
        else
            data = tag_end + (uint64_t)(u - pad) + 1;
    }
    if (!st && !(stop && (s.raw || s.base64)))
        s.appended = 0;
    if (!st)
        st = check_arrays(ctx, path, &s, f, data, size);
    fclose(f);
    if (st)
        return st;
    s.need = sat_add(s.need, sat_mul(s.piece_points, 3));
    if (max_points && s.points > max_points)
        return tt_error(ctx, TT_ERR_LIMIT,
                        "%s: declares %llu points, more than the limit of %llu (%s)", path,
                        (unsigned long long)s.points, (unsigned long long)max_points, limit_name);
    if (max_cells && s.cells > max_cells)
        return tt_error(ctx, TT_ERR_LIMIT,
                        "%s: declares %llu cells, more than the limit of %llu (%s)", path,
                        (unsigned long long)s.cells, (unsigned long long)max_cells, limit_name);
    if (s.need > sat_mul(size, s.ratio))
        return tt_error(ctx, TT_ERR_PARSE,
                        "%s: declares %llu points and %llu cells, at least %llu bytes of data%s, "
                        "but the file has %llu bytes (truncated or a corrupt count)",
                        path, (unsigned long long)s.points, (unsigned long long)s.cells,
                        (unsigned long long)s.need, s.ratio > 1 ? " before compression" : "",
                        (unsigned long long)size);
    return TT_OK;
}
