/* The context: error message, warnings, limits and allocator (never global). */
#include "grow_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MESSAGE_MAX 1024

struct tt_context {
    tt_allocator a;
    tt_status status;
    char message[MESSAGE_MAX];
    char **warnings;
    size_t nwarnings, capwarnings;
    uint64_t limits[TT_LIMIT_COUNT_];
    void *scratch; /* tt_scratch_: kept between calls (no page faults when reused) */
    size_t scratch_size;
};

static void *std_alloc(void *u, size_t n) { (void)u; return malloc(n); }
static void *std_realloc(void *u, void *p, size_t n) { (void)u; return realloc(p, n); }
static void std_free(void *u, void *p) { (void)u; free(p); }

static const char *const status_names[] = {
    "TT_OK",           "TT_ERR_USAGE",       "TT_ERR_IO",        "TT_ERR_PARSE",
    "TT_ERR_INVALID",  "TT_ERR_TOPOLOGY",    "TT_ERR_NOMEM",     "TT_ERR_LIMIT",
    "TT_ERR_UNSUPPORTED", "TT_ERR_NOT_FOUND", "TT_ERR_MESH",     "TT_ERR_EXISTS",
    "TT_ERR_INTERNAL", "TT_ERR_CANCELLED",
};

const char *tt_status_name(tt_status s)
{
    if ((unsigned)s < sizeof status_names / sizeof status_names[0])
        return status_names[s];
    return "TT_ERR_UNKNOWN";
}

tt_context *tt_context_create(const tt_allocator *allocator)
{
    tt_allocator a = {std_alloc, std_realloc, std_free, NULL};
    if (allocator)
        a = *allocator;
    tt_context *ctx = a.alloc(a.user, sizeof *ctx);
    if (!ctx)
        return NULL;
    memset(ctx, 0, sizeof *ctx);
    ctx->a = a;
    ctx->limits[TT_LIMIT_TREE_NODES] = 50000000ull;
    ctx->limits[TT_LIMIT_MESH_FACES] = 400000000ull;
    ctx->limits[TT_LIMIT_VOXELS] = 2000000000ull;
    ctx->limits[TT_LIMIT_OUTPUT_BYTES] = 16000000000ull;
    return ctx;
}

void tt_context_destroy(tt_context *ctx)
{
    if (!ctx)
        return;
    tt_clear_warnings(ctx);
    ctx->a.free(ctx->a.user, ctx->warnings);
    tt_free(ctx, ctx->scratch);
    ctx->a.free(ctx->a.user, ctx);
}

void *tt_scratch_(tt_context *ctx, size_t bytes)
{
    if (bytes <= ctx->scratch_size)
        return ctx->scratch;
    /* no realloc: the old contents are not needed, and copying them would
     * touch the new pages twice */
    tt_free(ctx, ctx->scratch);
    ctx->scratch_size = 0;
    ctx->scratch = tt_alloc(ctx, bytes);
    if (ctx->scratch)
        ctx->scratch_size = bytes;
    return ctx->scratch;
}

void tt_scratch_release_(tt_context *ctx)
{
    tt_free(ctx, ctx->scratch);
    ctx->scratch = NULL;
    ctx->scratch_size = 0;
}

const char *tt_context_message(const tt_context *ctx) { return ctx ? ctx->message : ""; }
tt_status tt_context_status(const tt_context *ctx) { return ctx ? ctx->status : TT_OK; }

tt_status tt_error(tt_context *ctx, tt_status status, const char *fmt, ...)
{
    if (!ctx)
        return status;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ctx->message, sizeof ctx->message, fmt, ap);
    va_end(ap);
    ctx->status = status;
    return status;
}

void tt_clear_error(tt_context *ctx)
{
    if (!ctx)
        return;
    ctx->status = TT_OK;
    ctx->message[0] = '\0';
}

void tt_warn(tt_context *ctx, const char *fmt, ...)
{
    if (!ctx)
        return;
    char buf[MESSAGE_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (ctx->nwarnings == ctx->capwarnings) {
        size_t cap = ctx->capwarnings ? 2 * ctx->capwarnings : 8;
        char **w = ctx->a.realloc(ctx->a.user, ctx->warnings, cap * sizeof *w);
        if (!w)
            return; /* a warning lost to memory exhaustion is not an error */
        ctx->warnings = w;
        ctx->capwarnings = cap;
    }
    size_t len = strlen(buf) + 1;
    char *copy = ctx->a.alloc(ctx->a.user, len);
    if (!copy)
        return;
    memcpy(copy, buf, len);
    ctx->warnings[ctx->nwarnings++] = copy;
}

size_t tt_warning_count(const tt_context *ctx) { return ctx ? ctx->nwarnings : 0; }

const char *tt_warning(const tt_context *ctx, size_t i)
{
    return ctx && i < ctx->nwarnings ? ctx->warnings[i] : NULL;
}

void tt_clear_warnings(tt_context *ctx)
{
    if (!ctx)
        return;
    for (size_t i = 0; i < ctx->nwarnings; i++)
        ctx->a.free(ctx->a.user, ctx->warnings[i]);
    ctx->nwarnings = 0;
}

void tt_context_set_limit(tt_context *ctx, tt_limit which, uint64_t value)
{
    if (ctx && (unsigned)which < TT_LIMIT_COUNT_)
        ctx->limits[which] = value;
}

uint64_t tt_context_limit(const tt_context *ctx, tt_limit which)
{
    return ctx && (unsigned)which < TT_LIMIT_COUNT_ ? ctx->limits[which] : 0;
}

void *tt_alloc(tt_context *ctx, size_t size)
{
    if (size == 0)
        return NULL;
    return ctx->a.alloc(ctx->a.user, size);
}

void *tt_calloc(tt_context *ctx, size_t count, size_t size)
{
    if (count == 0 || size == 0)
        return NULL;
    if (count > SIZE_MAX / size)
        return NULL;
    void *p = ctx->a.alloc(ctx->a.user, count * size);
    if (p)
        memset(p, 0, count * size);
    return p;
}

void *tt_realloc(tt_context *ctx, void *p, size_t size)
{
    if (size == 0) {
        ctx->a.free(ctx->a.user, p);
        return NULL;
    }
    return ctx->a.realloc(ctx->a.user, p, size);
}

void tt_free(tt_context *ctx, void *p)
{
    if (p)
        ctx->a.free(ctx->a.user, p);
}

int tt_grow_(tt_context *ctx, void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return 1;
    size_t c = *cap ? *cap : 16;
    while (c < need) {
        if (c > SIZE_MAX / 2 / elem)
            return 0;
        c *= 2;
    }
    void *q = tt_realloc(ctx, *p, c * elem);
    if (!q)
        return 0;
    *p = q;
    *cap = c;
    return 1;
}
