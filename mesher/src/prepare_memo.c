/* tt_prepare: the clear offsets of a joint remembered between passes.
 * pp_joint_offsets runs for every joint in every pass of step 3 and every
 * verification round, while most joints are the same as the last time.  A
 * joint's offsets are a function of its branches' polylines (the parent's,
 * then the children's, in order: points and radii), its clearance and the
 * base clearance; the memo keeps those inputs byte for byte with the
 * offsets, per joint segment, and hands the offsets back only when the
 * inputs are identical, so the result is the same as computing them again.
 * Out of memory here only means computing them again. */
#include "prepare_internal.h"

#include <string.h>

typedef struct memo_entry {
    unsigned char *key;
    size_t nkey;
    double *tb;
    size_t nb;
} memo_entry;

struct pp_memo {
    memo_entry *e;
    size_t n;              /* entries (segment indices) */
    unsigned char *scratch;
    size_t nscratch, cap;  /* the key of the last pp_memo_get */
};

static int put_bytes(pp_memo *m, const void *p, size_t n, tt_context *ctx)
{
    if (m->nscratch + n > m->cap) {
        size_t c = m->cap ? m->cap : 4096;
        while (c < m->nscratch + n)
            c *= 2;
        unsigned char *t = tt_realloc(ctx, m->scratch, c);
        if (!t)
            return 0;
        m->scratch = t;
        m->cap = c;
    }
    if (n)
        memcpy(m->scratch + m->nscratch, p, n);
    m->nscratch += n;
    return 1;
}

static int build_key(pp_work *w, const int32_t *segs, size_t nb, double clr)
{
    pp_memo *m = w->memo;
    m->nscratch = 0;
    int ok = put_bytes(m, &nb, sizeof nb, w->ctx) && put_bytes(m, &clr, sizeof clr, w->ctx) &&
             put_bytes(m, &w->opt->clearance, sizeof w->opt->clearance, w->ctx);
    for (size_t b = 0; b < nb && ok; b++) {
        const pp_seg *g = &w->s[segs[b]];
        ok = put_bytes(m, &g->n, sizeof g->n, w->ctx) &&
             put_bytes(m, g->p, g->n * sizeof *g->p, w->ctx);
    }
    return ok;
}

int pp_memo_get(pp_work *w, size_t s, const int32_t *segs, size_t nb, double clr, double *tb)
{
    if (!w->memo && !(w->memo = tt_calloc(w->ctx, 1, sizeof *w->memo)))
        return 0;
    if (!build_key(w, segs, nb, clr)) {
        w->memo->nscratch = 0;
        return 0;
    }
    const pp_memo *m = w->memo;
    if (s >= m->n || !m->e[s].key || m->e[s].nkey != m->nscratch || m->e[s].nb != nb ||
        memcmp(m->e[s].key, m->scratch, m->nscratch))
        return 0;
    memcpy(tb, m->e[s].tb, nb * sizeof *tb);
    return 1;
}

void pp_memo_put(pp_work *w, size_t s, size_t nb, const double *tb)
{
    pp_memo *m = w->memo;
    if (!m || !m->nscratch)
        return;
    if (s >= m->n) {
        size_t n = m->n ? m->n : 64;
        while (n <= s)
            n *= 2;
        memo_entry *e = tt_realloc(w->ctx, m->e, n * sizeof *e);
        if (!e)
            return;
        memset(e + m->n, 0, (n - m->n) * sizeof *e);
        m->e = e;
        m->n = n;
    }
    memo_entry *e = &m->e[s];
    unsigned char *k = tt_realloc(w->ctx, e->key, m->nscratch);
    double *t = k ? tt_realloc(w->ctx, e->tb, (nb ? nb : 1) * sizeof *t) : NULL;
    if (k)
        e->key = k;
    if (!k || !t) {
        e->nkey = 0; /* never matches */
        return;
    }
    e->tb = t;
    memcpy(e->key, m->scratch, m->nscratch);
    e->nkey = m->nscratch;
    memcpy(e->tb, tb, nb * sizeof *tb);
    e->nb = nb;
}

void pp_memo_free(pp_work *w)
{
    pp_memo *m = w->memo;
    if (!m)
        return;
    for (size_t i = 0; i < m->n; i++) {
        tt_free(w->ctx, m->e[i].key);
        tt_free(w->ctx, m->e[i].tb);
    }
    tt_free(w->ctx, m->e);
    tt_free(w->ctx, m->scratch);
    tt_free(w->ctx, m);
    w->memo = NULL;
}
