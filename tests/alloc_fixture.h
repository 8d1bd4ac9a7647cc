/* Allocation-failure loops (curl's torture mode, Lua's memory control): an
 * allocator given to tt_context_create that makes exactly the Nth allocation
 * through it fail, counts what is still allocated, and a driver that runs an
 * operation for N = 1, 2, 3 ... until it runs without an injected failure.
 * Every run must end with TT_OK or TT_ERR_NOMEM (with a message), leave
 * nothing allocated once the context is destroyed, and pass the operation's
 * own checks (no partial output).  No global state in the library: the
 * counting lives in the allocator's user pointer. */
#ifndef TT_ALLOC_FIXTURE_H
#define TT_ALLOC_FIXTURE_H

#include "tt_test.h"
#include "tubetree/mesher.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct fail_alloc {
    long count;   /* allocations asked for since armed (alloc, realloc growing a block) */
    long fail_at; /* 0: never fail; else the fail_at-th allocation returns NULL */
    long failed;  /* failures injected in this run */
    long live;    /* blocks allocated and not yet freed */
    int armed;
} fail_alloc;

static int fa_should_fail(fail_alloc *f)
{
    if (!f->armed)
        return 0;
    f->count++;
    if (f->fail_at && f->count == f->fail_at) {
        f->failed++;
        if (getenv("TT_ALLOC_TRAP")) /* under a debugger: stop where it fails */
            raise(SIGTRAP);
        return 1;
    }
    return 0;
}

static void *fa_alloc(void *u, size_t n)
{
    fail_alloc *f = u;
    if (fa_should_fail(f))
        return NULL;
    void *p = malloc(n);
    if (p)
        f->live++;
    return p;
}

static void *fa_realloc(void *u, void *p, size_t n)
{
    fail_alloc *f = u;
    if (fa_should_fail(f))
        return NULL;
    void *q = realloc(p, n);
    if (q && !p)
        f->live++;
    return q;
}

static void fa_free(void *u, void *p)
{
    fail_alloc *f = u;
    if (p)
        f->live--;
    free(p);
}

/* One run of the operation under test on a fresh context: returns the
 * operation's status; *bad = nonzero (with a printed reason) when its own
 * checks fail (e.g. an output file left behind after a failure). */
typedef tt_status (*alloc_op)(tt_context *ctx, void *user, int *bad);

/* How far N steps: every allocation up to `linear`, then by 1/8 of N (so an
 * operation with tens of thousands of allocations takes a few hundred runs;
 * the allocation points skipped are of the same kinds as those before). */
static long alloc_next_n(long n, long linear)
{
    return n < linear ? n + 1 : n + (n / 8 > 1 ? n / 8 : 1);
}

/* Run `op` for N = 1, 2, ... until a run sees no injected failure (which must
 * succeed).  Returns 0 when every run behaved; prints the count of
 * allocation points and of runs. */
static int alloc_failure_loop(const char *what, alloc_op op, void *user, long linear)
{
    long runs = 0, total = -1, nomem = 0, swallowed = 0;
    long first = getenv("TT_ALLOC_TRAP") ? atol(getenv("TT_ALLOC_TRAP")) : 1;
    for (long n = first > 0 ? first : 1;; n = alloc_next_n(n, linear)) {
        fail_alloc f = {0, 0, 0, 0, 0};
        tt_allocator a = {fa_alloc, fa_realloc, fa_free, &f};
        tt_context *ctx = tt_context_create(&a);
        if (!ctx) {
            fprintf(stderr, "%s: no context\n", what);
            return 1;
        }
        f.fail_at = n;
        f.armed = 1;
        if (getenv("TT_ALLOC_TRACE")) /* which N a crash happened at */
            fprintf(stderr, "%s: failing allocation %ld\n", what, n);
        int bad = 0;
        tt_status st = op(ctx, user, &bad);
        f.armed = 0;
        runs++;
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", tt_context_message(ctx));
        tt_context_destroy(ctx);
        if (f.live != 0) {
            fprintf(stderr, "%s: allocation %ld failed (status %s: %s): %ld blocks leaked\n",
                    what, n, tt_status_name(st), msg, f.live);
            return 1;
        }
        if (bad) {
            fprintf(stderr, "%s: allocation %ld failed (status %s: %s): the check above failed\n",
                    what, n, tt_status_name(st), msg);
            return 1;
        }
        if (f.failed == 0) { /* ran to the end: n is past the last allocation */
            total = f.count;
            if (st != TT_OK) {
                fprintf(stderr, "%s: with no failure injected: %s: %s\n", what,
                        tt_status_name(st), msg);
                return 1;
            }
            break;
        }
        if (st == TT_ERR_NOMEM) {
            nomem++;
            if (!msg[0]) {
                fprintf(stderr, "%s: allocation %ld: TT_ERR_NOMEM without a message\n", what, n);
                return 1;
            }
        } else if (st == TT_OK) {
            swallowed++; /* e.g. a warning lost, a cache not built: allowed */
            if (getenv("TT_ALLOC_TRACE"))
                fprintf(stderr, "%s: allocation %ld failed, the operation succeeded\n", what, n);
        } else {
            fprintf(stderr, "%s: allocation %ld failed, but the status is %s (%s), not "
                            "TT_ERR_NOMEM\n",
                    what, n, tt_status_name(st), msg);
            return 1;
        }
    }
    printf("%s: %ld allocations through tt_allocator, %ld runs (every N up to %ld, then "
           "steps of N/8): %ld ended TT_ERR_NOMEM, %ld succeeded despite the failure\n",
           what, total, runs, linear, nomem, swallowed);
    return 0;
}

#endif
