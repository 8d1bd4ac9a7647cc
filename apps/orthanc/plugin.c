/* libtubetree_orthanc.so: tubetree inside Orthanc.  A stable series (with
 * "Tubetree": {"AutoRun": true}) or POST /tubetree/series/{id} queues a job;
 * worker threads (jobs.c) run it and store the Surface Segmentation back as a
 * new series of the same study.  The callbacks here only queue and answer. */
#define _XOPEN_SOURCE 700
#include "tt_orthanc.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static tto_plugin plugin;

static void answer_json(OrthancPluginRestOutput *out, uint16_t status, char *text)
{
    const char *body = text ? text : "{\"Message\": \"out of memory\"}";
    if (status == 200)
        OrthancPluginAnswerBuffer(plugin.orthanc, out, body, (uint32_t)strlen(body), "application/json");
    else
        OrthancPluginSendHttpStatus(plugin.orthanc, out, status, body, (uint32_t)strlen(body));
    free(text);
}

static char *message_json(const char *fmt, const char *arg)
{
    char msg[512];
    snprintf(msg, sizeof msg, fmt, arg);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "Message", msg);
    char *text = cJSON_Print(o);
    cJSON_Delete(o);
    return text;
}

/* POST /tubetree/series/{id}: a job for the series, by hand. */
static OrthancPluginErrorCode on_series(OrthancPluginRestOutput *out, const char *url,
                                        const OrthancPluginHttpRequest *req)
{
    if (req->method != OrthancPluginHttpMethod_Post) {
        OrthancPluginSendMethodNotAllowed(plugin.orthanc, out, "POST");
        return OrthancPluginErrorCode_Success;
    }
    const char *series = req->groups[0];
    char uri[256];
    snprintf(uri, sizeof uri, "/series/%s", series);
    OrthancPluginMemoryBuffer b = {0};
    if (strlen(series) >= TTO_ID ||
        OrthancPluginRestApiGet(plugin.orthanc, &b, uri) != OrthancPluginErrorCode_Success) {
        answer_json(out, 404, message_json("no series %s in Orthanc", series));
        return OrthancPluginErrorCode_Success;
    }
    OrthancPluginFreeMemoryBuffer(plugin.orthanc, &b);
    unsigned id = tto_queue(&plugin, series, 0);
    answer_json(out, id ? 200 : 500, id ? tto_job_json(&plugin, id) : NULL);
    return OrthancPluginErrorCode_Success;
}

/* GET /tubetree/jobs and /tubetree/jobs/{job}. */
static OrthancPluginErrorCode on_jobs(OrthancPluginRestOutput *out, const char *url,
                                      const OrthancPluginHttpRequest *req)
{
    if (req->method != OrthancPluginHttpMethod_Get) {
        OrthancPluginSendMethodNotAllowed(plugin.orthanc, out, "GET");
        return OrthancPluginErrorCode_Success;
    }
    answer_json(out, 200, tto_jobs_json(&plugin));
    return OrthancPluginErrorCode_Success;
}

static OrthancPluginErrorCode on_job(OrthancPluginRestOutput *out, const char *url,
                                     const OrthancPluginHttpRequest *req)
{
    if (req->method != OrthancPluginHttpMethod_Get) {
        OrthancPluginSendMethodNotAllowed(plugin.orthanc, out, "GET");
        return OrthancPluginErrorCode_Success;
    }
    char *end = NULL;
    unsigned long id = strtoul(req->groups[0], &end, 10);
    char *text = (end && *end == '\0' && id > 0 && id < 0xffffffffUL)
                     ? tto_job_json(&plugin, (unsigned)id) : NULL;
    if (text)
        answer_json(out, 200, text);
    else
        answer_json(out, 404, message_json("no tubetree job %s", req->groups[0]));
    return OrthancPluginErrorCode_Success;
}

/* A stable series: queue it (the worker checks its modality). */
static OrthancPluginErrorCode on_change(OrthancPluginChangeType type, OrthancPluginResourceType kind,
                                        const char *id)
{
    if (type == OrthancPluginChangeType_StableSeries && plugin.cfg.autorun && id)
        tto_queue(&plugin, id, 1);
    return OrthancPluginErrorCode_Success;
}

/* "Tubetree": {"AutoRun", "Level", "Options", "Threads", "Modalities", "WorkDirectory"}. */
static void read_config(tto_config *cfg)
{
    const char *tmp = getenv("TMPDIR");
    memset(cfg, 0, sizeof *cfg);
    cfg->level = 2;
    cfg->workers = 1;
    snprintf(cfg->modalities[0], sizeof cfg->modalities[0], "CT");
    cfg->n_modalities = 1;
    snprintf(cfg->workdir, sizeof cfg->workdir, "%s", tmp && *tmp ? tmp : "/tmp");
    char *text = OrthancPluginGetConfiguration(plugin.orthanc);
    cJSON *all = text ? cJSON_Parse(text) : NULL;
    if (text)
        OrthancPluginFreeString(plugin.orthanc, text);
    cJSON *c = cJSON_GetObjectItem(all, "Tubetree"), *v;
    if (cJSON_IsBool(v = cJSON_GetObjectItem(c, "AutoRun")))
        cfg->autorun = cJSON_IsTrue(v);
    if (cJSON_IsNumber(v = cJSON_GetObjectItem(c, "Level")))
        cfg->level = v->valueint;
    if (cJSON_IsNumber(v = cJSON_GetObjectItem(c, "Threads")))
        cfg->workers = v->valueint;
    if (cJSON_IsString(v = cJSON_GetObjectItem(c, "Options")))
        snprintf(cfg->options, sizeof cfg->options, "%s", v->valuestring);
    if (cJSON_IsString(v = cJSON_GetObjectItem(c, "WorkDirectory")))
        snprintf(cfg->workdir, sizeof cfg->workdir, "%s", v->valuestring);
    if (cJSON_IsArray(v = cJSON_GetObjectItem(c, "Modalities"))) {
        cJSON *m;
        cfg->n_modalities = 0;
        cJSON_ArrayForEach(m, v) {
            if (cJSON_IsString(m) && cfg->n_modalities < 8)
                snprintf(cfg->modalities[cfg->n_modalities++], sizeof cfg->modalities[0], "%s",
                         m->valuestring);
        }
    }
    cJSON_Delete(all);
}

ORTHANC_PLUGINS_API int32_t OrthancPluginInitialize(OrthancPluginContext *context)
{
    memset(&plugin, 0, sizeof plugin);
    plugin.orthanc = context;
    if (!OrthancPluginCheckVersion(context)) {
        OrthancPluginLogError(context, "tubetree: this Orthanc is older than the plugin SDK it was built with");
        return -1;
    }
    OrthancPluginSetDescription(context, "tubetree: vessel surface (DICOM Surface Segmentation) "
                                         "for each stable CT series, as a new series of its study");
    read_config(&plugin.cfg);
    pthread_mutex_init(&plugin.lock, NULL);
    pthread_cond_init(&plugin.wake, NULL);
    if (tto_start(&plugin) != 0) {
        OrthancPluginLogError(context, "tubetree: could not start the worker threads");
        tto_stop(&plugin);
        return -1;
    }
    OrthancPluginRegisterRestCallback(context, "/tubetree/series/([^/]+)", on_series);
    OrthancPluginRegisterRestCallback(context, "/tubetree/jobs", on_jobs);
    OrthancPluginRegisterRestCallback(context, "/tubetree/jobs/([^/]+)", on_job);
    OrthancPluginRegisterOnChangeCallback(context, on_change);
    char line[800];
    snprintf(line, sizeof line, "tubetree: AutoRun %s, level %d, %d worker(s), work folder %s",
             plugin.cfg.autorun ? "on" : "off", plugin.cfg.level, plugin.n_workers, plugin.cfg.workdir);
    OrthancPluginLogWarning(context, line);
    return 0;
}

ORTHANC_PLUGINS_API void OrthancPluginFinalize(void)
{
    tto_stop(&plugin);
    pthread_cond_destroy(&plugin.wake);
    pthread_mutex_destroy(&plugin.lock);
}

ORTHANC_PLUGINS_API const char *OrthancPluginGetName(void)
{
    return "tubetree";
}

ORTHANC_PLUGINS_API const char *OrthancPluginGetVersion(void)
{
    return "0.1.0";
}
