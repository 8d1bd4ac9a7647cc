/* A line reader for hostile text files: bounded memory, NUL bytes refused,
 * LF and CRLF endings, line numbers for messages.  See line_reader.h. */
#include "line_reader.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define CHUNK ((size_t)1 << 16)

void tt_lines_init_file_(tt_lines *r, tt_context *ctx, const char *name, FILE *f)
{
    memset(r, 0, sizeof *r);
    r->ctx = ctx;
    r->name = name;
    r->f = f;
    r->max_line = TT_LINE_MAX_DEFAULT;
}

void tt_lines_init_mem_(tt_lines *r, tt_context *ctx, const char *name, const char *data,
                        size_t size)
{
    memset(r, 0, sizeof *r);
    r->ctx = ctx;
    r->name = name;
    r->data = data;
    r->len = size;
    r->eof = 1;
    r->max_line = TT_LINE_MAX_DEFAULT;
}

void tt_lines_free_(tt_lines *r)
{
    tt_free(r->ctx, r->chunk);
    tt_free(r->ctx, r->line);
    r->chunk = r->line = NULL;
    r->data = NULL;
}

/* File source: keep the unread tail, read more behind it.  Returns the
 * number of bytes added, 0 at end of file, (size_t)-1 on a read error. */
static size_t refill(tt_lines *r)
{
    size_t keep = r->len - r->pos;
    if (keep && r->pos)
        memmove(r->chunk, r->chunk + r->pos, keep);
    /* the buffer grows with the longest line, up to max_line + CHUNK */
    size_t cap = r->chunk_cap;
    if (cap - keep < CHUNK) {
        size_t grown = cap ? 2 * cap : CHUNK;
        if (grown < keep + CHUNK)
            grown = keep + CHUNK;
        if (grown > r->max_line + CHUNK)
            grown = r->max_line + CHUNK;
        char *c = tt_realloc(r->ctx, r->chunk, grown);
        if (!c) {
            r->nomem = 1;
            return (size_t)-1;
        }
        r->chunk = c;
        r->chunk_cap = cap = grown;
    }
    r->pos = 0;
    r->len = keep;
    r->data = r->chunk;
    size_t want = cap - keep < CHUNK ? cap - keep : CHUNK;
    size_t got = fread(r->chunk + keep, 1, want, r->f);
    if (got == 0) {
        if (ferror(r->f))
            return (size_t)-1;
        r->eof = 1;
    }
    r->len += got;
    return got;
}

static int fail(tt_lines *r, tt_status *st, tt_status code, const char *what)
{
    *st = tt_error(r->ctx, code, "%s:%llu: %s", r->name, (unsigned long long)r->lineno, what);
    return -1;
}

int tt_lines_next_(tt_lines *r, char **line, size_t *len, tt_status *st)
{
    *st = TT_OK;
    size_t scanned = 0; /* bytes after pos known to hold no newline */
    const char *nl = NULL;
    for (;;) {
        size_t avail = r->len - r->pos;
        if (avail > scanned)
            nl = memchr(r->data + r->pos + scanned, '\n', avail - scanned);
        if (nl)
            break;
        scanned = avail;
        if (scanned > r->max_line) {
            r->lineno++;
            char msg[96];
            snprintf(msg, sizeof msg, "line longer than %zu bytes (not a text file?)", r->max_line);
            return fail(r, st, TT_ERR_PARSE, msg);
        }
        if (r->eof)
            break;
        if (refill(r) == (size_t)-1) {
            int e = errno;
            r->lineno++;
            *st = tt_error(r->ctx, r->nomem ? TT_ERR_NOMEM : TT_ERR_IO, "%s:%llu: %s", r->name,
                           (unsigned long long)r->lineno,
                           r->nomem ? "out of memory" : (e ? strerror(e) : "read error"));
            return -1;
        }
    }
    size_t n = nl ? (size_t)(nl - (r->data + r->pos)) : r->len - r->pos;
    if (!nl && n == 0)
        return 0; /* end of input */
    r->lineno++;
    if (n > r->max_line) {
        char msg[96];
        snprintf(msg, sizeof msg, "line longer than %zu bytes (not a text file?)", r->max_line);
        return fail(r, st, TT_ERR_PARSE, msg);
    }
    const char *src = r->data + r->pos;
    if (memchr(src, '\0', n))
        return fail(r, st, TT_ERR_PARSE, "binary data (a NUL byte): not a text file");
    if (n + 1 > r->line_cap) {
        size_t cap = r->line_cap ? r->line_cap : 256;
        while (cap < n + 1)
            cap *= 2;
        char *b = tt_realloc(r->ctx, r->line, cap);
        if (!b)
            return fail(r, st, TT_ERR_NOMEM, "out of memory");
        r->line = b;
        r->line_cap = cap;
    }
    memcpy(r->line, src, n);
    size_t consumed = n + (nl != NULL);
    r->pos += consumed;
    r->offset += consumed;
    if (n && r->line[n - 1] == '\r')
        n--;
    r->line[n] = '\0';
    *line = r->line;
    *len = n;
    return 1;
}

int tt_is_space_(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

char *tt_next_token_(char **s)
{
    char *p = *s;
    while (*p && tt_is_space_((unsigned char)*p))
        p++;
    if (!*p) {
        *s = p;
        return NULL;
    }
    char *tok = p;
    while (*p && !tt_is_space_((unsigned char)*p))
        p++;
    if (*p)
        *p++ = '\0';
    *s = p;
    return tok;
}

const char *tt_token_display_(const char *tok, char buf[48])
{
    size_t i = 0;
    for (; tok[i] && i < 40; i++) {
        unsigned char c = (unsigned char)tok[i];
        buf[i] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
    }
    if (tok[i]) {
        memcpy(buf + i, "...", 3);
        i += 3;
    }
    buf[i] = '\0';
    return buf;
}

int tt_parse_double_(const char *tok, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(tok, &end);
    if (end == tok || *end)
        return 0;
    *v = x; /* overflow gives +-HUGE_VAL: callers check finiteness */
    return 1;
}

int tt_parse_int64_(const char *tok, int64_t *v, int *range)
{
    char *end;
    *range = 0;
    errno = 0;
    long long x = strtoll(tok, &end, 10);
    if (end == tok || *end)
        return 0;
    if (errno == ERANGE) {
        *range = 1;
        return 0;
    }
    *v = (int64_t)x;
    return 1;
}
