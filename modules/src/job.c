/* tt_job: the data a pipeline run carries from stage to stage, and what it
 * records for the report (timings, memory, facts, warnings, files). */
#include "stages.h"

#include <stdatomic.h>
#include <string.h>

typedef struct fact {
    const char *stage; /* static stage name */
    char *key;
    double value;
    char *text; /* NULL for numbers */
} fact;

struct tt_job {
    tt_context *ctx;
    char *input, *output, *outdir;
    tt_volume volume;
    tt_tree *raw_tree, *tree;
    tt_tree *fit_tree; /* the fit target of tree, or NULL */
    tt_mesh base, surface;
    tt_tile_stats tile_stats;
    int has_tile_stats;
    tt_mesh_report check;
    int has_check;
    fact *facts;
    size_t nfacts, capfacts;
    int facts_lost; /* a fact could not be stored (out of memory) */
    char **files;
    size_t nfiles, capfiles;
    char **warnings;
    size_t nwarnings, capwarnings;
    tt_stage_record *records;
    size_t nrecords, caprecords;
    tt_progress_fn progress;
    void *progress_user;
    atomic_int cancelled;
    const tt_stage *stage; /* running */
    int stage_index, stage_count;
};

static char *dup_str(tt_context *ctx, const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = tt_alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* Grow *arr (element size es) to hold n + 1 elements. */
static int grow(tt_context *ctx, void **arr, size_t *cap, size_t n, size_t es)
{
    if (n < *cap)
        return 1;
    size_t nc = *cap ? 2 * *cap : 16;
    void *na = tt_realloc(ctx, *arr, nc * es);
    if (!na)
        return 0;
    *arr = na;
    *cap = nc;
    return 1;
}

tt_status tt_job_create(tt_context *ctx, tt_job **out)
{
    *out = NULL;
    tt_job *job = tt_calloc(ctx, 1, sizeof *job);
    if (!job)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    job->ctx = ctx;
    tt_volume_init(&job->volume);
    tt_mesh_init(&job->base);
    tt_mesh_init(&job->surface);
    atomic_init(&job->cancelled, 0);
    *out = job;
    return TT_OK;
}

void tt_job_destroy(tt_job *job)
{
    if (!job)
        return;
    tt_context *ctx = job->ctx;
    tt_free(ctx, job->input);
    tt_free(ctx, job->output);
    tt_free(ctx, job->outdir);
    tt_volume_free(&job->volume);
    tt_tree_destroy(job->raw_tree);
    tt_tree_destroy(job->tree);
    tt_tree_destroy(job->fit_tree);
    tt_mesh_free(&job->base);
    tt_mesh_free(&job->surface);
    for (size_t i = 0; i < job->nfacts; i++) {
        tt_free(ctx, job->facts[i].key);
        tt_free(ctx, job->facts[i].text);
    }
    tt_free(ctx, job->facts);
    for (size_t i = 0; i < job->nfiles; i++)
        tt_free(ctx, job->files[i]);
    tt_free(ctx, job->files);
    for (size_t i = 0; i < job->nwarnings; i++)
        tt_free(ctx, job->warnings[i]);
    tt_free(ctx, job->warnings);
    tt_free(ctx, job->records);
    tt_free(ctx, job);
}

static tt_status set_str(tt_job *job, char **slot, const char *s)
{
    char *d = NULL;
    if (s && !(d = dup_str(job->ctx, s)))
        return tt_error(job->ctx, TT_ERR_NOMEM, "out of memory");
    tt_free(job->ctx, *slot);
    *slot = d;
    return TT_OK;
}

tt_status tt_job_set_input(tt_job *job, const char *path) { return set_str(job, &job->input, path); }
const char *tt_job_input(const tt_job *job) { return job->input; }
tt_status tt_job_set_output(tt_job *job, const char *path) { return set_str(job, &job->output, path); }
const char *tt_job_output(const tt_job *job) { return job->output; }
tt_status tt_job_set_outdir(tt_job *job, const char *dir) { return set_str(job, &job->outdir, dir); }
const char *tt_job_outdir(const tt_job *job) { return job->outdir; }

tt_volume *tt_job_volume(tt_job *job) { return &job->volume; }

int tt_job_has(const tt_job *job, tt_kind kind)
{
    switch (kind) {
    case TT_KIND_PATH: return job->input != NULL;
    case TT_KIND_VOLUME: return job->volume.data != NULL;
    case TT_KIND_TREE: return job->raw_tree != NULL || job->tree != NULL;
    case TT_KIND_MESH: return job->base.face_count > 0 || job->surface.face_count > 0;
    case TT_KIND_NONE:
    default: return 1;
    }
}

void tt_job_set_raw_tree(tt_job *job, tt_tree *tree)
{
    if (tree != job->raw_tree)
        tt_tree_destroy(job->raw_tree);
    job->raw_tree = tree;
}

const tt_tree *tt_job_raw_tree(const tt_job *job) { return job->raw_tree; }

void tt_job_set_tree(tt_job *job, tt_tree *tree)
{
    if (tree != job->tree) {
        tt_tree_destroy(job->tree);
        tt_job_set_fit_tree(job, NULL); /* it belonged to the old tree */
    }
    job->tree = tree;
}

const tt_tree *tt_job_tree(const tt_job *job) { return job->tree ? job->tree : job->raw_tree; }

void tt_job_set_fit_tree(tt_job *job, tt_tree *tree)
{
    if (tree != job->fit_tree)
        tt_tree_destroy(job->fit_tree);
    job->fit_tree = tree;
}

const tt_tree *tt_job_fit_tree(const tt_job *job)
{
    return job->fit_tree ? job->fit_tree : tt_job_tree(job);
}

tt_mesh *tt_job_base_mesh(tt_job *job) { return &job->base; }
tt_mesh *tt_job_surface(tt_job *job) { return &job->surface; }

const tt_mesh *tt_job_final_mesh(const tt_job *job)
{
    if (job->surface.face_count > 0)
        return &job->surface;
    if (job->base.face_count > 0)
        return &job->base;
    return NULL;
}

void tt_job_set_tile_stats(tt_job *job, const tt_tile_stats *stats)
{
    job->tile_stats = *stats;
    job->has_tile_stats = 1;
}

const tt_tile_stats *tt_job_tile_stats(const tt_job *job)
{
    return job->has_tile_stats ? &job->tile_stats : NULL;
}

void tt_job_set_check(tt_job *job, const tt_mesh_report *report)
{
    job->check = *report;
    job->has_check = 1;
}

const tt_mesh_report *tt_job_check(const tt_job *job) { return job->has_check ? &job->check : NULL; }

static tt_status add_fact(tt_job *job, const char *key, double value, const char *text)
{
    tt_context *ctx = job->ctx;
    if (!grow(ctx, (void **)&job->facts, &job->capfacts, job->nfacts, sizeof *job->facts)) {
        job->facts_lost = 1;
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    }
    fact f = {job->stage ? job->stage->name : "job", dup_str(ctx, key), value, NULL};
    if (text)
        f.text = dup_str(ctx, text);
    if (!f.key || (text && !f.text)) {
        tt_free(ctx, f.key);
        tt_free(ctx, f.text);
        job->facts_lost = 1;
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    }
    job->facts[job->nfacts++] = f;
    return TT_OK;
}

tt_status tt_job_fact(tt_job *job, const char *key, double value)
{
    return add_fact(job, key, value, NULL);
}

tt_status tt_job_fact_text(tt_job *job, const char *key, const char *value)
{
    return add_fact(job, key, 0, value ? value : "");
}

size_t tt_job_fact_count(const tt_job *job) { return job->nfacts; }

int tt_job_facts_lost_(tt_job *job)
{
    int lost = job->facts_lost;
    job->facts_lost = 0;
    return lost;
}

void tt_job_fact_get(const tt_job *job, size_t i, const char **stage, const char **key,
                     double *value, const char **text)
{
    const fact *f = &job->facts[i];
    if (stage)
        *stage = f->stage;
    if (key)
        *key = f->key;
    if (value)
        *value = f->value;
    if (text)
        *text = f->text;
}

tt_status tt_job_add_file(tt_job *job, const char *path)
{
    if (!grow(job->ctx, (void **)&job->files, &job->capfiles, job->nfiles, sizeof *job->files))
        return tt_error(job->ctx, TT_ERR_NOMEM, "out of memory");
    char *d = dup_str(job->ctx, path);
    if (!d)
        return tt_error(job->ctx, TT_ERR_NOMEM, "out of memory");
    job->files[job->nfiles++] = d;
    return TT_OK;
}

tt_status tt_job_rebase_files_(tt_job *job, const char *old_dir, const char *new_dir)
{
    size_t ol = strlen(old_dir), nl = strlen(new_dir);
    for (size_t i = 0; i < job->nfiles; i++) {
        const char *f = job->files[i];
        if (strncmp(f, old_dir, ol) != 0 || (f[ol] != '/' && f[ol] != 0))
            continue;
        size_t rest = strlen(f + ol);
        char *nf = tt_alloc(job->ctx, nl + rest + 1);
        if (!nf)
            return tt_error(job->ctx, TT_ERR_NOMEM, "out of memory");
        memcpy(nf, new_dir, nl);
        memcpy(nf + nl, f + ol, rest + 1);
        tt_free(job->ctx, job->files[i]);
        job->files[i] = nf;
    }
    /* warnings that name a file written into the temporary directory */
    for (size_t i = 0; i < job->nwarnings; i++) {
        const char *w = job->warnings[i], *at = strstr(w, old_dir);
        if (!at)
            continue;
        size_t wl = strlen(w);
        char *nw = tt_alloc(job->ctx, wl - ol + nl + 1);
        if (!nw)
            return tt_error(job->ctx, TT_ERR_NOMEM, "out of memory");
        size_t pre = (size_t)(at - w);
        memcpy(nw, w, pre);
        memcpy(nw + pre, new_dir, nl);
        memcpy(nw + pre + nl, at + ol, wl - pre - ol + 1);
        tt_free(job->ctx, job->warnings[i]);
        job->warnings[i] = nw;
    }
    return TT_OK;
}

size_t tt_job_file_count(const tt_job *job) { return job->nfiles; }
const char *tt_job_file(const tt_job *job, size_t i) { return i < job->nfiles ? job->files[i] : NULL; }

tt_status tt_job_record_(tt_job *job, const tt_stage_record *rec)
{
    tt_context *ctx = job->ctx;
    if (!grow(ctx, (void **)&job->records, &job->caprecords, job->nrecords, sizeof *job->records))
        return TT_ERR_NOMEM;
    tt_stage_record r = *rec;
    r.first_warning = job->nwarnings;
    r.warnings = 0;
    for (size_t i = 0; i < tt_warning_count(ctx); i++) {
        if (!grow(ctx, (void **)&job->warnings, &job->capwarnings, job->nwarnings,
                  sizeof *job->warnings))
            return TT_ERR_NOMEM;
        char *w = dup_str(ctx, tt_warning(ctx, i));
        if (!w)
            return TT_ERR_NOMEM;
        job->warnings[job->nwarnings++] = w;
        r.warnings++;
    }
    tt_clear_warnings(ctx);
    job->records[job->nrecords++] = r;
    return TT_OK;
}

size_t tt_job_record_count(const tt_job *job) { return job->nrecords; }
const tt_stage_record *tt_job_record(const tt_job *job, size_t i)
{
    return i < job->nrecords ? &job->records[i] : NULL;
}
size_t tt_job_warning_count(const tt_job *job) { return job->nwarnings; }
const char *tt_job_warning(const tt_job *job, size_t i)
{
    return i < job->nwarnings ? job->warnings[i] : NULL;
}

void tt_job_set_progress(tt_job *job, tt_progress_fn fn, void *user)
{
    job->progress = fn;
    job->progress_user = user;
}

void tt_job_cancel(tt_job *job) { atomic_store(&job->cancelled, 1); }

void tt_job_begin_stage_(tt_job *job, const tt_stage *stage, int index, int count)
{
    job->stage = stage;
    job->stage_index = index;
    job->stage_count = count;
}

tt_status tt_job_progress(tt_context *ctx, tt_job *job, double fraction)
{
    if (fraction < 0)
        fraction = 0;
    if (fraction > 1)
        fraction = 1;
    if (job->progress && job->progress(job->progress_user, job->stage ? job->stage->name : "job",
                                       job->stage_index, job->stage_count, fraction))
        atomic_store(&job->cancelled, 1);
    if (atomic_load(&job->cancelled))
        return tt_error(ctx, TT_ERR_CANCELLED, "%s: cancelled",
                        job->stage ? job->stage->name : "job");
    return TT_OK;
}
