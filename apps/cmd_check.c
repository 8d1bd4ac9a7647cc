/* tubetree check MESH: the mesh checker's properties as JSON on stdout;
 * exit status 1 when the mesh is not a consistently oriented 2-manifold. */
#include "cli.h"
#include "commands.h"

#include <cjson/cJSON.h>

static const tt_param_def own[] = {
    {"self-intersections", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "also count intersecting face pairs: faces meeting anywhere but at the vertices and edges they share (quads split along the shorter diagonal; self_intersections_either_diagonal: with both splits)",
     "Self-intersections", 0, 0, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static const cli_spec spec = {
    "check", "MESH.{obj,ply,vtp,vtk,stl,glb} [--self-intersections]",
    "Checks a mesh: manifold edges and vertices, orientation, boundary loops, components,\n"
    "Euler characteristic, degenerate faces, optionally self-intersections.  Prints JSON;\n"
    "exits 1 when the mesh is not a consistently oriented 2-manifold.",
    NULL, NULL, {own, NULL, NULL}, 1, 1, NULL,
};

int cmd_check(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    tt_check_options opt = {tt_params_bool(c.params, "self-intersections")};
    tt_status st = tt_import_mesh(c.ctx, c.pos[0], &m, NULL);
    if (!st)
        st = tt_mesh_check(c.ctx, &m, &opt, &r);
    if (!st) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", c.pos[0]);
        const struct {
            const char *key;
            size_t v;
        } counts[] = {
            {"vertices", r.vertices}, {"faces", r.faces}, {"edges", r.edges},
            {"unused_vertices", r.unused_vertices}, {"degenerate_faces", r.degenerate_faces},
            {"boundary_edges", r.boundary_edges}, {"nonmanifold_edges", r.nonmanifold_edges},
            {"misoriented_edges", r.misoriented_edges},
            {"nonmanifold_vertices", r.nonmanifold_vertices},
            {"boundary_loops", r.boundary_loops}, {"components", r.components},
        };
        for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++)
            cJSON_AddNumberToObject(o, counts[i].key, (double)counts[i].v);
        cJSON_AddNumberToObject(o, "euler", (double)r.euler);
        cJSON_AddNumberToObject(o, "face_size", m.face_size);
        if (r.self_intersections_checked)
            cJSON_AddNumberToObject(o, "self_intersections", (double)r.self_intersections);
        else
            cJSON_AddNullToObject(o, "self_intersections");
        if (r.self_intersections_checked)
            cJSON_AddNumberToObject(o, "self_intersections_either_diagonal",
                                    (double)r.self_intersections_either_diagonal);
        cJSON_AddNumberToObject(o, "folds", (double)r.folds);
        cJSON_AddNumberToObject(o, "fold_angle_deg", TT_FOLD_ANGLE_DEG);
        cJSON_AddBoolToObject(o, "manifold", r.manifold);
        cJSON_AddBoolToObject(o, "oriented", r.oriented);
        cJSON_AddBoolToObject(o, "closed", r.closed);
        char *text = cJSON_Print(o);
        cJSON_Delete(o);
        if (text)
            printf("%s\n", text);
        cJSON_free(text);
        rc = r.oriented ? 0 : 1;
    } else {
        rc = cli_fail(&c, st);
    }
    tt_mesh_free(&m);
    cli_end(&c);
    return rc;
}
