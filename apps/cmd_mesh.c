/* tubetree mesh TREE -o OUT: a centerline file to a surface (or, with
 * --level 0, the paper's quad base mesh), with the tiling statistics. */
#include "cli.h"
#include "commands.h"

#include <cjson/cJSON.h>
#include <string.h>

static const tt_param_def own[] = {
    {"stats", TT_PARAM_PATH, NULL, 0, 0, NULL,
     "write the tiling statistics as JSON (segments, joints, branches, backward, leaves, "
     "cross_sections, slabs, vertices, quads, tilejoint_visits, max_twist_deg, seconds)",
     "Statistics", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static const char *const defaults[] = {"self-intersections", "false", NULL};

static const cli_spec spec = {
    "mesh", "TREE.{swc,vtp,tre} -o OUT.{obj,ply,vtp,vtk,stl,glb} [options]",
    "Meshes a centerline tree: prepare, tile (the paper's quad base mesh), subdivide, write.\n"
    "--level 0 writes the base mesh; --no-prepare tiles the cross-sections exactly as given.",
    "prepare", "export", {cli_opt_output_file, own, NULL}, 1, 1, defaults,
};

static tt_status write_stats(tt_context *ctx, const tt_tile_stats *s, const char *path)
{
    cJSON *o = cJSON_CreateObject();
    const struct {
        const char *key;
        size_t v;
    } counts[] = {
        {"components", s->components}, {"segments", s->segments}, {"joints", s->joints},
        {"branching_joints", s->branching_joints}, {"branches", s->branches},
        {"backward", s->backward}, {"leaves", s->leaves}, {"cross_sections", s->cross_sections},
        {"slabs", s->slabs}, {"vertices", s->vertices}, {"quads", s->quads},
        {"tilejoint_visits", s->tilejoint_visits},
    };
    for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++)
        cJSON_AddNumberToObject(o, counts[i].key, (double)counts[i].v);
    cJSON_AddNumberToObject(o, "max_twist_deg", s->max_twist_deg);
    cJSON_AddNumberToObject(o, "seconds", s->seconds);
    char *text = cJSON_Print(o);
    cJSON_Delete(o);
    if (!text)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    tt_output out;
    tt_status st = tt_output_open(ctx, path, &out);
    if (!st) {
        fprintf((FILE *)out.file, "%s\n", text);
        st = tt_output_commit(&out);
    }
    cJSON_free(text);
    return st;
}

int cmd_mesh(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    tt_job *job;
    const char *out = tt_params_string(c.params, "output");
    tt_status st = cli_run_stages(&c, "OUT", 1, "prepare", "export", &job);
    const char *stats = tt_params_string(c.params, "stats");
    if (!st && stats)
        st = write_stats(c.ctx, tt_job_tile_stats(job), stats);
    cli_print_warnings(&c, job); /* repairs and removed branches; also when it failed */
    if (!st && !c.quiet) {
        const tt_mesh *m = tt_job_final_mesh(job);
        fprintf(stderr, "tubetree mesh: wrote %s: %zu vertices, %zu %s\n", out, m->point_count,
                m->face_count, m->face_size == 4 ? "quads" : "triangles");
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
