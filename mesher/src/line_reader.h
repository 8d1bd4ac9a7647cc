/* Private to mesher/: a line reader for hostile text files (SWC, OBJ, ASCII
 * PLY).  Reads a FILE* in fixed chunks or a memory block, hands out one
 * NUL-terminated line at a time with the line ending (LF or CRLF) removed,
 * and refuses what is not text: a NUL byte or a line longer than max_line.
 * Memory is bounded by max_line, never by the file size. */
#ifndef TT_LINE_READER_H
#define TT_LINE_READER_H

#include "tubetree/mesher.h"

#include <stdint.h>
#include <stdio.h>

#define TT_LINE_MAX_DEFAULT ((size_t)1 << 20) /* 1 MiB */

typedef struct tt_lines {
    tt_context *ctx;
    const char *name;  /* for messages */
    FILE *f;           /* NULL: memory source */
    const char *data;  /* memory source, or the chunk buffer of a file source */
    char *chunk;       /* owned chunk buffer (file source) */
    size_t chunk_cap;
    int nomem;
    size_t len, pos;   /* valid bytes in data, next unread byte */
    int eof;           /* no more bytes beyond data[len) */
    char *line;        /* current line, NUL-terminated */
    size_t line_cap;
    size_t max_line;
    uint64_t lineno;   /* 1-based number of the current line (0 before the first) */
    uint64_t offset;   /* bytes consumed so far, i.e. file offset after the current line */
} tt_lines;

/* Source: an open FILE* (not closed by the reader) positioned where reading starts. */
void tt_lines_init_file_(tt_lines *r, tt_context *ctx, const char *name, FILE *f);
void tt_lines_init_mem_(tt_lines *r, tt_context *ctx, const char *name, const char *data,
                        size_t size);
/* 1: *line and *len hold the next line; 0: end of input; -1: error (ctx holds
 * "NAME:LINE: ..." and *st its status). */
int tt_lines_next_(tt_lines *r, char **line, size_t *len, tt_status *st);
void tt_lines_free_(tt_lines *r);

/* Whitespace of all text formats here: space, tab, CR, VT, FF. */
int tt_is_space_(int c);
/* Next whitespace-delimited token of *s (advances *s, writes a NUL after the
 * token); NULL when none is left. */
char *tt_next_token_(char **s);
/* The token for a message: at most 40 bytes, non-printable bytes as '?'. */
const char *tt_token_display_(const char *tok, char buf[48]);
/* Strict numbers: the whole token must be consumed.  Return 0 when it is not
 * a number (or, for integers, out of range: then *range = 1). */
int tt_parse_double_(const char *tok, double *v);
int tt_parse_int64_(const char *tok, int64_t *v, int *range);

#endif
