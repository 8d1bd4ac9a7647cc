/* tt_pipeline_run: runs stages in order, supplies the first stage's input
 * from the job's input path, and records time, memory and warnings per stage. */
#define _POSIX_C_SOURCE 200809L
#include "stages.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <unistd.h>

static double cpu_seconds(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

static double peak_rss_mb(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

static double rss_mb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f)
        return 0;
    unsigned long size = 0, resident = 0;
    int n = fscanf(f, "%lu %lu", &size, &resident);
    fclose(f);
    if (n != 2)
        return 0;
    return (double)resident * (double)sysconf(_SC_PAGESIZE) / (1024.0 * 1024.0);
}

static const char *extension(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot : "";
}

int tt_is_tree_path(const char *path)
{
    if (!path)
        return 0;
    const char *e = extension(path);
    return !strcasecmp(e, ".swc") || !strcasecmp(e, ".vtp") || !strcasecmp(e, ".tre");
}

tt_status tt_tree_read_any(tt_context *ctx, const tt_params *params, const char *path,
                           tt_tree **out)
{
    *out = NULL;
    const char *e = extension(path);
    tt_status st;
    if (!strcasecmp(e, ".swc"))
        st = tt_swc_read(ctx, path, out);
    else if (!strcasecmp(e, ".tre"))
        st = tt_tre_read(ctx, path, out);
    else if (!strcasecmp(e, ".vtp"))
        st = tt_vmtk_read(ctx, path, tt_params_string(params, "radius-array"),
                          tt_params_double(params, "path-tolerance"), out);
    else
        return tt_error(ctx, TT_ERR_UNSUPPORTED,
                        "%s: not a centerline file (expected .swc, .vtp or .tre)", path);
    if (st)
        return st;
    static const double scale[] = {1.0, 10.0, 1000.0}; /* mm|cm|m */
    int u = tt_params_enum(params, "units");
    if (u > 0 && u < 3)
        tt_tree_scale(*out, scale[u]);
    return TT_OK;
}

/* Fill the stage's input from the job's input path when the job lacks it. */
static tt_status supply_input(tt_context *ctx, const tt_params *params, const tt_stage *s,
                              tt_job *job)
{
    if (tt_job_has(job, s->input))
        return TT_OK;
    const char *in = tt_job_input(job);
    if (in && s->input == TT_KIND_TREE) {
        tt_tree *t;
        tt_status st = tt_tree_read_any(ctx, params, in, &t);
        if (st)
            return st;
        tt_job_set_raw_tree(job, t);
        return TT_OK;
    }
    if (in && s->input == TT_KIND_MESH)
        return tt_mesh_read(ctx, in, tt_job_base_mesh(job));
    return tt_error(ctx, TT_ERR_USAGE, "stage %s needs a %s as input and the job has none%s%s",
                    s->name, tt_kind_name(s->input), in ? " (input: " : "", in ? in : "");
}

tt_status tt_pipeline_run(tt_context *ctx, const tt_params *params, const char *first,
                          const char *last, tt_job *job)
{
    const tt_stage *a = first ? tt_stage_find(first) : NULL;
    if (first && !a)
        return tt_error(ctx, TT_ERR_USAGE, "unknown stage '%s'", first);
    if (!a) {
        if (tt_job_has(job, TT_KIND_MESH))
            a = tt_stage_find("subdivide");
        else if (tt_job_has(job, TT_KIND_TREE) || tt_is_tree_path(tt_job_input(job)))
            a = tt_stage_find("prepare");
        else if (tt_job_has(job, TT_KIND_VOLUME))
            a = tt_stage_find("extract");
        else
            a = tt_stage_find("read");
    }
    const tt_stage *b = last ? tt_stage_find(last) : tt_stages()[tt_stage_count() - 1];
    if (!b)
        return tt_error(ctx, TT_ERR_USAGE, "unknown stage '%s'", last);
    int ia = tt_stage_index(a), ib = tt_stage_index(b);
    if (ia > ib)
        return tt_error(ctx, TT_ERR_USAGE, "stage %s comes after %s", a->name, b->name);
    tt_clear_warnings(ctx);
    for (int i = ia; i <= ib; i++) {
        const tt_stage *s = tt_stages()[i];
        tt_job_begin_stage_(job, s, i - ia, ib - ia + 1);
        double t0 = tt_clock_seconds(), c0 = cpu_seconds();
        tt_status st = tt_job_progress(ctx, job, 0.0);
        if (!st)
            st = supply_input(ctx, params, s, job);
        if (!st)
            st = s->run(ctx, params, job);
        if (tt_job_facts_lost_(job) && !st)
            st = tt_error(ctx, TT_ERR_NOMEM, "out of memory for the facts of stage %s", s->name);
        if (!st)
            st = tt_job_progress(ctx, job, 1.0);
        tt_stage_record rec = {s->name, st, tt_clock_seconds() - t0, cpu_seconds() - c0,
                               peak_rss_mb(), rss_mb(), 0, 0};
        if (tt_job_record_(job, &rec) != TT_OK && !st)
            st = tt_error(ctx, TT_ERR_NOMEM, "out of memory");
        if (st) {
            tt_job_begin_stage_(job, NULL, 0, 0);
            return st;
        }
    }
    tt_job_begin_stage_(job, NULL, 0, 0);
    return TT_OK;
}
