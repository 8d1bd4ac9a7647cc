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
        if (attribute(t, "format", fmt, sizeof fmt) && strcmp(fmt, "appended") == 0) {
            if (count(t, "offset", &off))
                return tt_error(ctx, TT_ERR_PARSE, "%s: DataArray attribute offset is not a count",
                                path);
            if (s->appended < APPENDED_MAX)
                s->offset[s->appended++] = off;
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

/* The headers in front of each appended array, raw or base64 (VTK reads its sizes, and
 * allocates from them, before the data): a byte count, or for compressed
 * data the block count, block sizes and compressed sizes.  They must fit the
 * file, and compressed blocks may expand at most by the compressor's ratio. */
static tt_status check_appended(tt_context *ctx, const char *path, const scan *s, FILE *f,
                                uint64_t data, uint64_t size)
{
    const int w = s->header64;
    const uint64_t hs = w ? 8 : 4;
    for (size_t a = 0; a < s->appended; ++a) {
        uint64_t at = sat_add(data, s->offset[a]), v = 0;
        const int b64 = s->base64;
        /* file bytes taken by k bytes of header or data */
#define ENCODED(k) (b64 ? sat_mul(((k) + 2) / 3, 4) : (k))
        if (!header_int(f, at, 0, w, b64, s->big, &v))
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: appended DataArray %zu (offset %llu) starts past the end of the file",
                            path, a, (unsigned long long)s->offset[a]);
        if (s->ratio == 1) {
            if (sat_add(ENCODED(hs), ENCODED(v)) > size - at)
                return tt_error(ctx, TT_ERR_PARSE,
                                "%s: appended DataArray %zu (offset %llu) declares %llu bytes, past "
                                "the end of the file", path, a, (unsigned long long)s->offset[a],
                                (unsigned long long)v);
            continue;
        }
        uint64_t blocks = v, block = 0, last = 0, packed = 0;
        if (blocks > (size - at) / hs || !header_int(f, at, 1, w, b64, s->big, &block) ||
            !header_int(f, at, 2, w, b64, s->big, &last))
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: appended DataArray %zu (offset %llu) declares %llu compressed blocks, "
                            "more than the file holds", path, a, (unsigned long long)s->offset[a],
                            (unsigned long long)blocks);
        for (uint64_t b = 0; b < blocks; ++b) {
            uint64_t c = 0;
            if (!header_int(f, at, 3 + b, w, b64, s->big, &c))
                return tt_error(ctx, TT_ERR_PARSE,
                                "%s: appended DataArray %zu: its block sizes run past the end of "
                                "the file", path, a);
            packed = sat_add(packed, c);
        }
        uint64_t start = sat_add(at, ENCODED((3 + blocks) * hs));
        uint64_t unpacked = sat_add(sat_mul(blocks ? blocks - 1 : 0, block), last ? last : block);
        if (start > size || ENCODED(packed) > size - start ||
            unpacked > sat_add(sat_mul(packed, s->ratio), 65536) || last > block ||
            (blocks && block == 0) /* VTK divides by it */)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: appended DataArray %zu (offset %llu) declares %llu bytes in %llu "
                            "compressed blocks of %llu bytes, which the file cannot hold (corrupt "
                            "header or offset)", path, a, (unsigned long long)s->offset[a],
                            (unsigned long long)unpacked, (unsigned long long)blocks,
                            (unsigned long long)packed);
#undef ENCODED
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
            st = tag(ctx, path, &s, t, &stop);
            tag_end = base + i + 1;
        }
        base += got;
    }
    if (!st && stop && (s.raw || s.base64) && s.appended) {
        /* the raw data starts after the '_' that follows <AppendedData ...> */
        char pad[256];
        size_t n = fseeko(f, (off_t)tag_end, SEEK_SET) == 0 ? fread(pad, 1, sizeof pad, f) : 0;
        const char *u = memchr(pad, '_', n);
        if (!u)
            st = tt_error(ctx, TT_ERR_PARSE, "%s: no '_' at the start of the appended data", path);
        else
            st = check_appended(ctx, path, &s, f, tag_end + (uint64_t)(u - pad) + 1, size);
    }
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
