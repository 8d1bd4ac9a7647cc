/* The tubetree Orthanc plugin: shared state of the plugin (plugin.c: Orthanc's
 * entry points, REST routes, the change callback) and its job queue and worker
 * threads (jobs.c: fetch a series, run the pipeline, store the result). */
#ifndef TT_ORTHANC_H
#define TT_ORTHANC_H

#include <orthanc/OrthancCPlugin.h>
#include <pthread.h>
#include <stddef.h>

#include "tubetree/tubetree.h"

#define TTO_MAX_WORKERS 16
#define TTO_ID 128

typedef enum { TTO_QUEUED, TTO_RUNNING, TTO_DONE, TTO_FAILED, TTO_SKIPPED } tto_state;

typedef struct tto_job {
    unsigned id;
    char series[TTO_ID];      /* Orthanc's series id */
    int autorun;              /* queued by the StableSeries change */
    tto_state state;
    char stage[32];           /* while running: the fetch/pipeline stage/store */
    double created, started, finished;      /* Unix seconds; 0 = not yet */
    double t_fetch, t_pipeline, t_store;    /* seconds */
    int instances;
    char message[1024];       /* the failure's message (or why skipped) */
    char out_series[TTO_ID];  /* the new series in Orthanc */
    char out_instances[4][TTO_ID];
    int n_out;
    tt_job *running;          /* the pipeline's job while it runs (for cancel) */
} tto_job;

typedef struct tto_config {
    int autorun;              /* "AutoRun" (false) */
    int level;                /* "Level" (2) */
    char options[1024];       /* "Options" ("") */
    int workers;              /* "Threads" (1) */
    char modalities[8][16];   /* "Modalities" (["CT"]): AutoRun runs these */
    int n_modalities;
    char workdir[512];        /* "WorkDirectory" ($TMPDIR or /tmp) */
} tto_config;

typedef struct tto_plugin {
    OrthancPluginContext *orthanc;
    tto_config cfg;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    tto_job **jobs;           /* by id - 1 */
    size_t n_jobs, cap_jobs;
    int stopping;
    pthread_t workers[TTO_MAX_WORKERS];
    int n_workers;
} tto_plugin;

/* Unix time in seconds. */
double tto_now(void);
/* Start/stop the worker threads (cfg.workers of them). */
int tto_start(tto_plugin *p);
void tto_stop(tto_plugin *p);
/* Queue a job for an Orthanc series (copied); its id, 0 when out of memory. */
unsigned tto_queue(tto_plugin *p, const char *series, int autorun);
/* A job's JSON (malloc'ed text) / all jobs as a JSON array; NULL when out of
 * memory or (by id) unknown. */
char *tto_job_json(tto_plugin *p, unsigned id);
char *tto_jobs_json(tto_plugin *p);

#endif
