/* The plugin's jobs: a table of every job since Orthanc started, worker
 * threads that take the queued ones in order, and one job's work — fetch the
 * series' instances from Orthanc into a temporary folder, run the pipeline
 * (tt_run), store the DICOM results back through POST /instances, remove the
 * folder.  Never called from Orthanc's callbacks except tto_queue and the
 * JSON views, which only take the lock. */
#define _XOPEN_SOURCE 700
#include "tt_orthanc.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <ftw.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* Modalities of series that are results, not images: AutoRun leaves them be
 * (among them the plugin's own Surface Segmentation series). */
static const char *const not_images[] = {"SEG", "SR", "PR", "KO", "RTSTRUCT", "REG", "DOC", NULL};

static const char *state_name(tto_state s)
{
    static const char *const names[] = {"queued", "running", "done", "failed", "skipped"};
    return names[s];
}

double tto_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

unsigned tto_queue(tto_plugin *p, const char *series, int autorun)
{
    tto_job *j = calloc(1, sizeof *j);
    if (!j)
        return 0;
    snprintf(j->series, sizeof j->series, "%s", series);
    j->autorun = autorun;
    j->state = TTO_QUEUED;
    j->created = tto_now();
    pthread_mutex_lock(&p->lock);
    if (p->n_jobs == p->cap_jobs) {
        size_t cap = p->cap_jobs ? 2 * p->cap_jobs : 64;
        tto_job **grown = realloc(p->jobs, cap * sizeof *grown);
        if (!grown) {
            pthread_mutex_unlock(&p->lock);
            free(j);
            return 0;
        }
        p->jobs = grown;
        p->cap_jobs = cap;
    }
    p->jobs[p->n_jobs++] = j;
    j->id = (unsigned)p->n_jobs;
    pthread_cond_signal(&p->wake);
    pthread_mutex_unlock(&p->lock);
    return j->id;
}

/* ---- one job --------------------------------------------------------------- */

typedef struct run {
    tto_plugin *p;
    tto_job *j;
    char tmp[600], dicom[640], out[640];
    char message[1024];
} run;

static int failf(run *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
    return -1;
}

static void set_stage(run *r, const char *stage)
{
    pthread_mutex_lock(&r->p->lock);
    snprintf(r->j->stage, sizeof r->j->stage, "%s", stage);
    pthread_mutex_unlock(&r->p->lock);
}

static int progress(void *user, const char *stage, int index, int count, double fraction)
{
    run *r = user;
    set_stage(r, stage);
    return 0;
}

/* GET uri into a NUL-terminated buffer (the caller frees it). */
static char *rest_get(run *r, const char *uri, size_t *size)
{
    OrthancPluginMemoryBuffer b = {0};
    if (OrthancPluginRestApiGet(r->p->orthanc, &b, uri) != OrthancPluginErrorCode_Success)
        return NULL;
    char *text = malloc((size_t)b.size + 1);
    if (text) {
        memcpy(text, b.data, b.size);
        text[b.size] = '\0';
        if (size)
            *size = b.size;
    }
    OrthancPluginFreeMemoryBuffer(r->p->orthanc, &b);
    return text;
}

static int in_list(const char *s, const char *const *list)
{
    for (; *list; list++)
        if (strcmp(s, *list) == 0)
            return 1;
    return 0;
}

static int write_file(const char *path, const char *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t n = fwrite(data, 1, size, f);
    return (fclose(f) == 0 && n == size) ? 0 : -1;
}

/* The series' instances into r->dicom; returns their count or -1. */
static int fetch(run *r, cJSON *instances)
{
    int n = 0;
    cJSON *it;
    cJSON_ArrayForEach(it, instances) {
        char uri[256], path[700];
        if (!cJSON_IsString(it))
            continue;
        snprintf(uri, sizeof uri, "/instances/%s/file", it->valuestring);
        size_t size = 0;
        char *data = rest_get(r, uri, &size);
        if (!data)
            return failf(r, "could not read instance %s of series %s from Orthanc",
                         it->valuestring, r->j->series);
        snprintf(path, sizeof path, "%s/IM%06d.dcm", r->dicom, ++n);
        int bad = write_file(path, data, size);
        free(data);
        if (bad)
            return failf(r, "could not write %s: %s", path, strerror(errno));
    }
    if (n == 0)
        return failf(r, "series %s has no instances", r->j->series);
    return n;
}

/* The message of the pipeline with the temporary folder named as the series. */
static void pipeline_message(run *r, const char *msg)
{
    const char *at = strstr(msg, r->dicom);
    if (at)
        failf(r, "%.*sseries %s%s", (int)(at - msg), msg, r->j->series, at + strlen(r->dicom));
    else
        failf(r, "%s", msg);
}

static int pipeline(run *r)
{
    const tto_config *cfg = &r->p->cfg;
    tt_context *ctx = tt_context_create(NULL);
    if (!ctx)
        return failf(r, "out of memory");
    tt_params *params = NULL;
    tt_job *job = NULL;
    char level[16], opts[sizeof cfg->options];
    char *argv[128];
    const char *pos[1];
    int argc = 0, npos = 0;
    snprintf(level, sizeof level, "%d", cfg->level);
    snprintf(opts, sizeof opts, "%s", cfg->options);
    for (char *save = NULL, *t = strtok_r(opts, " \t\n", &save); t && argc < 128;
         t = strtok_r(NULL, " \t\n", &save))
        argv[argc++] = t;
    tt_status st = tt_params_create(ctx, &params);
    if (!st)
        st = tt_params_add_stages(ctx, params, NULL, NULL);
    if (!st)
        st = tt_params_set(ctx, params, "caps", "true"); /* as tubetree run */
    if (!st)
        st = tt_params_set(ctx, params, "level", level);
    if (!st)
        st = tt_params_parse_args(ctx, params, argc, argv, pos, 0, &npos);
    if (!st)
        st = tt_job_create(ctx, &job);
    if (!st) {
        tt_job_set_progress(job, progress, r);
        pthread_mutex_lock(&r->p->lock);
        r->j->running = job;
        int stopping = r->p->stopping;
        pthread_mutex_unlock(&r->p->lock);
        if (stopping)
            tt_job_cancel(job);
        st = tt_run(ctx, params, r->dicom, r->out, 0, job);
        pthread_mutex_lock(&r->p->lock);
        r->j->running = NULL;
        pthread_mutex_unlock(&r->p->lock);
    }
    if (st)
        pipeline_message(r, tt_context_message(ctx));
    tt_job_destroy(job);
    tt_params_destroy(params);
    tt_context_destroy(ctx);
    return st ? -1 : 0;
}

static char *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *data = NULL;
    long n = -1;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && n < 0x7fffffffL &&
        fseek(f, 0, SEEK_SET) == 0 && (data = malloc((size_t)n + 1)) &&
        fread(data, 1, (size_t)n, f) != (size_t)n) {
        free(data);
        data = NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return data;
}

/* POST each DICOM file of the result (the Surface Segmentation, a labelmap
 * SEG when there is one) to /instances. */
static int store(run *r)
{
    DIR *d = opendir(r->out);
    if (!d)
        return failf(r, "the pipeline left no results in %s", r->out);
    struct dirent *e;
    int stored = 0, bad = 0;
    while (!bad && (e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".dcm") != 0)
            continue;
        char path[1024];
        size_t size = 0;
        snprintf(path, sizeof path, "%s/%s", r->out, e->d_name);
        char *data = read_file(path, &size);
        if (!data) {
            bad = failf(r, "could not read the result %s", e->d_name);
            break;
        }
        OrthancPluginMemoryBuffer b = {0};
        OrthancPluginErrorCode ec = OrthancPluginRestApiPost(r->p->orthanc, &b, "/instances", data,
                                                             (uint32_t)size);
        free(data);
        if (ec != OrthancPluginErrorCode_Success) {
            bad = failf(r, "Orthanc refused the result %s (%s)", e->d_name,
                        OrthancPluginGetErrorDescription(r->p->orthanc, ec));
            break;
        }
        cJSON *ans = cJSON_ParseWithLength(b.data, b.size);
        OrthancPluginFreeMemoryBuffer(r->p->orthanc, &b);
        cJSON *id = cJSON_GetObjectItem(ans, "ID"), *series = cJSON_GetObjectItem(ans, "ParentSeries");
        pthread_mutex_lock(&r->p->lock);
        /* OutputSeries: the Surface Segmentation's (whatever order readdir gives) */
        if (cJSON_IsString(series) && (!r->j->out_series[0] || !strcmp(e->d_name, "surface-seg.dcm")))
            snprintf(r->j->out_series, TTO_ID, "%s", series->valuestring);
        if (cJSON_IsString(id) && r->j->n_out < 4)
            snprintf(r->j->out_instances[r->j->n_out++], TTO_ID, "%s", id->valuestring);
        pthread_mutex_unlock(&r->p->lock);
        cJSON_Delete(ans);
        stored++;
    }
    closedir(d);
    if (!bad && stored == 0)
        return failf(r, "the pipeline wrote no DICOM result");
    return bad ? -1 : 0;
}

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    return remove(path);
}

/* The series' facts: -1 failed, 1 skipped, 0 go on (instances in *instances). */
static int check_series(run *r, cJSON **series)
{
    char uri[256];
    snprintf(uri, sizeof uri, "/series/%s", r->j->series);
    char *text = rest_get(r, uri, NULL);
    *series = text ? cJSON_Parse(text) : NULL;
    free(text);
    if (!*series)
        return failf(r, "no series %s in Orthanc", r->j->series);
    cJSON *tags = cJSON_GetObjectItem(*series, "MainDicomTags");
    cJSON *mod = cJSON_GetObjectItem(tags, "Modality");
    const char *modality = cJSON_IsString(mod) ? mod->valuestring : "";
    if (!r->j->autorun)
        return 0;
    if (in_list(modality, not_images)) {
        failf(r, "series %s is %s, not an image series", r->j->series, modality);
        return 1;
    }
    const tto_config *cfg = &r->p->cfg;
    for (int i = 0; i < cfg->n_modalities; i++)
        if (strcmp(modality, cfg->modalities[i]) == 0)
            return 0;
    char list[160] = "";
    for (int i = 0; i < cfg->n_modalities; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "",
                 cfg->modalities[i]);
    return failf(r, "series %s is %s: AutoRun takes %s only", r->j->series,
                 *modality ? modality : "of no modality", list);
}

static void run_job(tto_plugin *p, tto_job *j)
{
    run r = {p, j, "", "", "", ""};
    cJSON *series = NULL;
    double t0 = mono(), t1 = t0, t2 = t0;
    int rc = check_series(&r, &series), n = 0;
    if (rc == 0) {
        set_stage(&r, "fetch");
        snprintf(r.tmp, sizeof r.tmp, "%s/tubetree-job-%u-XXXXXX", p->cfg.workdir, j->id);
        if (!mkdtemp(r.tmp))
            rc = failf(&r, "could not make a temporary folder in %s: %s", p->cfg.workdir,
                       strerror(errno));
    }
    if (rc == 0) {
        snprintf(r.dicom, sizeof r.dicom, "%s/dicom", r.tmp);
        snprintf(r.out, sizeof r.out, "%s/result", r.tmp);
        if (mkdir(r.dicom, 0700) != 0)
            rc = failf(&r, "could not make %s: %s", r.dicom, strerror(errno));
    }
    if (rc == 0 && (n = fetch(&r, cJSON_GetObjectItem(series, "Instances"))) < 0)
        rc = -1;
    t1 = mono();
    if (rc == 0)
        rc = pipeline(&r);
    t2 = mono();
    if (rc == 0) {
        set_stage(&r, "store");
        rc = store(&r);
    }
    double t3 = mono();
    cJSON_Delete(series);
    if (r.tmp[0] && strstr(r.tmp, "tubetree-job-"))
        nftw(r.tmp, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    pthread_mutex_lock(&p->lock);
    j->instances = n > 0 ? n : 0;
    j->t_fetch = t1 - t0;
    j->t_pipeline = t2 - t1;
    j->t_store = t3 - t2;
    j->finished = tto_now();
    j->state = rc == 0 ? TTO_DONE : rc > 0 ? TTO_SKIPPED : TTO_FAILED;
    j->stage[0] = '\0';
    snprintf(j->message, sizeof j->message, "%s", r.message);
    pthread_mutex_unlock(&p->lock);
    if (rc < 0) {
        char line[1200];
        snprintf(line, sizeof line, "tubetree: job %u (series %s) failed: %s", j->id, j->series,
                 r.message);
        OrthancPluginLogWarning(p->orthanc, line);
    }
}

/* ---- workers ---------------------------------------------------------------- */

static tto_job *next_queued(tto_plugin *p)
{
    for (size_t i = 0; i < p->n_jobs; i++)
        if (p->jobs[i]->state == TTO_QUEUED)
            return p->jobs[i];
    return NULL;
}

static void *worker(void *arg)
{
    tto_plugin *p = arg;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        tto_job *j = NULL;
        while (!p->stopping && !(j = next_queued(p)))
            pthread_cond_wait(&p->wake, &p->lock);
        if (p->stopping)
            break;
        j->state = TTO_RUNNING;
        j->started = tto_now();
        pthread_mutex_unlock(&p->lock);
        run_job(p, j);
        pthread_mutex_lock(&p->lock);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

int tto_start(tto_plugin *p)
{
    int n = p->cfg.workers < 1 ? 1 : p->cfg.workers > TTO_MAX_WORKERS ? TTO_MAX_WORKERS : p->cfg.workers;
    for (p->n_workers = 0; p->n_workers < n; p->n_workers++)
        if (pthread_create(&p->workers[p->n_workers], NULL, worker, p) != 0)
            return -1;
    return 0;
}

void tto_stop(tto_plugin *p)
{
    pthread_mutex_lock(&p->lock);
    p->stopping = 1;
    for (size_t i = 0; i < p->n_jobs; i++)
        if (p->jobs[i]->running)
            tt_job_cancel(p->jobs[i]->running);
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (int i = 0; i < p->n_workers; i++)
        pthread_join(p->workers[i], NULL);
    p->n_workers = 0;
    for (size_t i = 0; i < p->n_jobs; i++)
        free(p->jobs[i]);
    free(p->jobs);
    p->jobs = NULL;
    p->n_jobs = p->cap_jobs = 0;
}

/* ---- JSON views --------------------------------------------------------------- */

static void add_time(cJSON *o, const char *key, double t)
{
    if (t <= 0) {
        cJSON_AddNullToObject(o, key);
        return;
    }
    char text[40];
    time_t s = (time_t)t;
    struct tm tm;
    gmtime_r(&s, &tm);
    size_t n = strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(text + n, sizeof text - n, ".%03dZ", (int)((t - (double)s) * 1000));
    cJSON_AddStringToObject(o, key, text);
}

static cJSON *job_object(const tto_plugin *p, const tto_job *j)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "ID", j->id);
    cJSON_AddStringToObject(o, "Series", j->series);
    cJSON_AddStringToObject(o, "State", state_name(j->state));
    cJSON_AddBoolToObject(o, "AutoRun", j->autorun);
    if (j->state == TTO_RUNNING)
        cJSON_AddStringToObject(o, "Stage", j->stage);
    add_time(o, "Created", j->created);
    add_time(o, "Started", j->started);
    add_time(o, "Finished", j->finished);
    cJSON *s = cJSON_AddObjectToObject(o, "Seconds");
    cJSON_AddNumberToObject(s, "Queued", (j->started > 0 ? j->started : tto_now()) - j->created);
    if (j->finished > 0) {
        cJSON_AddNumberToObject(s, "Fetch", j->t_fetch);
        cJSON_AddNumberToObject(s, "Pipeline", j->t_pipeline);
        cJSON_AddNumberToObject(s, "Store", j->t_store);
        cJSON_AddNumberToObject(s, "Total", j->finished - j->started);
    }
    cJSON_AddNumberToObject(o, "Instances", j->instances);
    cJSON_AddStringToObject(o, "Message", j->message);
    if (j->out_series[0])
        cJSON_AddStringToObject(o, "OutputSeries", j->out_series);
    cJSON *ids = cJSON_AddArrayToObject(o, "OutputInstances");
    for (int i = 0; i < j->n_out; i++)
        cJSON_AddItemToArray(ids, cJSON_CreateString(j->out_instances[i]));
    return o;
}

char *tto_job_json(tto_plugin *p, unsigned id)
{
    char *text = NULL;
    pthread_mutex_lock(&p->lock);
    if (id >= 1 && id <= p->n_jobs) {
        cJSON *o = job_object(p, p->jobs[id - 1]);
        text = cJSON_Print(o);
        cJSON_Delete(o);
    }
    pthread_mutex_unlock(&p->lock);
    return text;
}

char *tto_jobs_json(tto_plugin *p)
{
    pthread_mutex_lock(&p->lock);
    cJSON *a = cJSON_CreateArray();
    for (size_t i = 0; i < p->n_jobs; i++)
        cJSON_AddItemToArray(a, job_object(p, p->jobs[i]));
    pthread_mutex_unlock(&p->lock);
    char *text = cJSON_Print(a);
    cJSON_Delete(a);
    return text;
}
