/* The 3D Slicer module description against SlicerExecutionModel's parser
 * rules, the CLI spellings Slicer uses, VMTK-style centerlines and Slicer
 * markups (issue 17). */
#include "slicer_xml_check.h"
#include "tt_test.h"
#include "tubetree/tubetree.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Check xml after replacing `from` by `to` (once): the rule message or NULL. */
static const char *check_mutated(const char *xml, const char *from, const char *to, char *msg,
                                 size_t size)
{
    const char *at = strstr(xml, from);
    if (!at)
        return "mutation target missing";
    size_t n = strlen(xml) + strlen(to) + 1;
    char *m = malloc(n);
    size_t head = (size_t)(at - xml);
    memcpy(m, xml, head);
    strcpy(m + head, to);
    strcat(m, at + strlen(from));
    const char *err;
    sx_node *root = sx_parse(m, &err);
    const char *r = root ? sx_check(root, msg, size) : err;
    if (r && r != msg) {
        snprintf(msg, size, "%s", r);
        r = msg;
    }
    sx_free(root);
    free(m);
    return r;
}

TEST(slicer_xml_keeps_parser_rules)
{
    tt_context *ctx = tt_context_create(NULL);
    char *xml, msg[512];
    CHECK_OK(ctx, tt_slicer_xml(ctx, &xml));
    const char *err;
    sx_node *root = sx_parse(xml, &err);
    CHECK_MSG(root, "not XML: %s", err);
    const char *bad = sx_check(root, msg, sizeof msg);
    CHECK_MSG(!bad, "SlicerExecutionModel would refuse it: %s", bad);
    /* the module's own facts */
    static const char *const meta[] = {"category", "title", "description", "version",
                                       "documentation-url", "license", "contributor",
                                       "acknowledgements", NULL};
    for (const char *const *m = meta; *m; m++) {
        const char *t = sx_kid_text(root, *m);
        CHECK_MSG(t && *t, "<%s> missing or empty", *m);
    }
    /* every parameter: its own label and text; booleans unchecked by default
     * (Slicer passes a checked box as a bare flag), none "Do not: ..." */
    int nparams = 0, nindex = 0, lumen = 0, no_caps = 0;
    for (int g = 0; g < root->nkid; g++) {
        const sx_node *grp = root->kid[g];
        if (strcmp(grp->tag, "parameters"))
            continue;
        for (int k = 0; k < grp->nkid; k++) {
            const sx_node *p = grp->kid[k];
            if (!sx_in(p->tag, sx_param_tags))
                continue;
            nparams++;
            const char *name = sx_kid_text(p, "name"), *label = sx_kid_text(p, "label");
            const char *desc = sx_kid_text(p, "description");
            CHECK_MSG(label && *label && strcmp(label, name), "%s: no label of its own", name);
            CHECK_MSG(desc && strlen(desc) > 10, "%s: no description", name);
            CHECK_MSG(strncmp(label, "Do not", 6), "%s: label '%s'", name, label);
            if (!strcmp(p->tag, "boolean"))
                CHECK_MSG(!strcmp(sx_kid_text(p, "default"), "false"), "%s: default on", name);
            nindex += sx_kid(p, "index") != NULL;
            if (!strcmp(p->tag, "point")) /* Slicer converts its RAS points to LPS for us */
                CHECK(sx_attr(p, "coordinateSystem") && !strcmp(sx_attr(p, "coordinateSystem"), "lps"));
            lumen += !strcmp(name, "lumen_low") || !strcmp(name, "lumen_high");
            if (!strcmp(name, "no_caps")) {
                no_caps = 1;
                CHECK(strstr(label, "open") != NULL); /* says what the checkbox does */
            }
            CHECK_MSG(strcmp(name, "caps"), "caps offered although it is on by default");
        }
    }
    CHECK(nparams >= 30);
    CHECK_EQ(nindex, 1); /* the volume */
    CHECK_EQ(lumen, 2);
    CHECK(no_caps);
    sx_free(root);

    /* the checker bites on each rule */
    CHECK(check_mutated(xml, "<longflag>radius_min</longflag>", "<longflag>radius-min</longflag>",
                        msg, sizeof msg) && strstr(msg, "<longflag> can only contain"));
    CHECK(check_mutated(xml, "<longflag>level</longflag>", "<flag>lv</flag>", msg, sizeof msg) &&
          strstr(msg, "one character"));
    CHECK(check_mutated(xml, "<index>0</index>", "<index>1</index>", msg, sizeof msg) &&
          strstr(msg, "indices"));
    CHECK(check_mutated(xml, "<index>0</index>", "<index>0</index><longflag>v</longflag>", msg,
                        sizeof msg) && strstr(msg, "index"));
    CHECK(check_mutated(xml, "<channel>output</channel>", "<channel>out</channel>", msg,
                        sizeof msg) && strstr(msg, "channel"));
    CHECK(check_mutated(xml, "<label>Vessel surface</label>", "<tooltip>x</tooltip>", msg,
                        sizeof msg) && strstr(msg, "Unrecognized"));
    CHECK(check_mutated(xml, "<default>direction</default>", "<default>sideways</default>", msg,
                        sizeof msg) && strstr(msg, "elements"));
    CHECK(check_mutated(xml, "<name>level</name>", "<name>2level</name>", msg, sizeof msg));
    CHECK(check_mutated(xml, "type=\"model\"", "type=\"mesh\"", msg, sizeof msg));
    tt_free(ctx, xml);
    tt_context_destroy(ctx);
    return 0;
}

/* The longflags as Slicer writes them ('_'), the hyphen spellings, no_ forms. */
TEST(params_accept_slicer_longflags)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_slicer_params_create(ctx, &p));
    CHECK(tt_params_bool(p, "caps")); /* the module closes the ends by default */
    char *argv[] = {"--radius_min", "1.5", "--radius-max=12", "--no_caps", "--no-smooth",
                    "--lumen_low", "150", "--no_merge_joints", "--verify_rounds", "3", "in.nrrd"};
    const char *pos[2];
    int npos = 0;
    CHECK_OK(ctx, tt_params_parse_args(ctx, p, 11, argv, pos, 2, &npos));
    CHECK_EQ(npos, 1);
    CHECK_NEAR(tt_params_double(p, "radius-min"), 1.5, 0);
    CHECK_NEAR(tt_params_double(p, "radius-max"), 12, 0);
    CHECK_NEAR(tt_params_double(p, "lumen-low"), 150, 0);
    CHECK(tt_params_is_set(p, "lumen-low"));
    CHECK(!tt_params_bool(p, "caps") && !tt_params_bool(p, "smooth") &&
          !tt_params_bool(p, "merge-joints"));
    CHECK_EQ(tt_params_int(p, "verify-rounds"), 3);
    char *bad[] = {"--radius__min", "1"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 2, bad, pos, 2, &npos), TT_ERR_USAGE);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

static tt_tree *shifted_y(tt_context *ctx, double dx, double dy)
{
    char swc[1024];
    snprintf(swc, sizeof swc,
             "1 1 %g %g 0 2.0 -1\n2 1 %g %g 6 2.0 1\n3 1 %g %g 12 2.0 2\n4 1 %g %g 18 1.4 3\n"
             "5 1 %g %g 24 1.4 4\n6 1 %g %g 18 1.2 3\n7 1 %g %g 24 1.2 6\n",
             dx, dy, dx, dy, dx, dy, dx + 4, dy, dx + 8, dy, dx - 4, dy, dx - 8, dy);
    tt_tree *t = NULL;
    if (tt_swc_parse(ctx, "y.swc", swc, strlen(swc), &t))
        return NULL;
    return t;
}

static double *array(tt_context *ctx, const char *path, const char *name, size_t *n, char *space)
{
    double *v = NULL;
    if (tt_vtp_read_array(ctx, path, name, &v, n, space))
        return NULL;
    return v;
}

TEST(centerlines_vtp_vmtk_arrays_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = shifted_y(ctx, 30, -20);
    CHECK(t);
    const char *path = tt_test_tmp("c.vtp");
    CHECK_OK(ctx, tt_vmtk_write_space(ctx, t, path, "RAS"));
    size_t nc, nt, ng, nb, na, nr, np;
    char space[8];
    double *cid = array(ctx, path, "CenterlineIds", &nc, space);
    CHECK(cid && !strcmp(space, "RAS"));
    double *tid = array(ctx, path, "TractIds", &nt, NULL);
    double *gid = array(ctx, path, "GroupIds", &ng, NULL);
    double *blank = array(ctx, path, "Blanking", &nb, NULL);
    double *ab = array(ctx, path, "Abscissas", &na, NULL);
    double *r = array(ctx, path, "MaximumInscribedSphereRadius", &nr, NULL);
    double *xyz = array(ctx, path, NULL, &np, NULL);
    CHECK(tid && gid && blank && ab && r && xyz);
    /* two centerlines (root -> each leaf), each cut into trunk + branch */
    CHECK_EQ(tt_tree_segment_count(t), 3);
    CHECK_EQ(nc, 4);
    CHECK(nt == 4 && ng == 4 && nb == 4 && na == np && nr == np);
    int trunk_groups = 0;
    for (size_t i = 0; i < nc; i++) {
        CHECK_NEAR(cid[i], i / 2, 0);
        CHECK_NEAR(tid[i], i % 2, 0);
        CHECK_NEAR(blank[i], 0, 0);
        trunk_groups += tid[i] == 0 && gid[i] == 0;
    }
    CHECK_EQ(trunk_groups, 2); /* the shared trunk: one group in both centerlines */
    CHECK(gid[1] != gid[3]);   /* the branches: a group each */
    /* RAS: x and y negated; abscissas from 0 along each centerline */
    CHECK_NEAR(xyz[0], -30, 1e-9);
    CHECK_NEAR(xyz[1], 20, 1e-9);
    CHECK_NEAR(ab[0], 0, 1e-12);
    for (size_t i = 1; i < na; i++)
        CHECK(ab[i] >= ab[i - 1] || ab[i] == 0);
    CHECK(ab[na - 1] > 20);
    /* read back: the same tree, in LPS */
    tt_tree *back = NULL;
    CHECK_OK(ctx, tt_vmtk_read(ctx, path, NULL, 0, &back));
    CHECK_EQ(tt_tree_segment_count(back), 3);
    CHECK_EQ(tt_tree_section_count(back), tt_tree_section_count(t));
    const tt_section *s0 = tt_tree_sections(back);
    CHECK_NEAR(s0[0].c[0], 30, 1e-9);
    CHECK_NEAR(s0[0].c[1], -20, 1e-9);
    CHECK_NEAR(s0[0].r, 2.0, 1e-9);
    double *v[] = {cid, tid, gid, blank, ab, r, xyz};
    for (int i = 0; i < 7; i++)
        tt_free(ctx, v[i]);
    tt_tree_destroy(back);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(markups_curves_and_seed_files)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = shifted_y(ctx, 10, 5);
    CHECK(t);
    const char *path = tt_test_tmp("c.mrk.json");
    CHECK_OK(ctx, tt_markups_write_curves(ctx, t, path, "RAS"));
    char *text = tt_test_read_file(path, NULL);
    cJSON *root = text ? cJSON_Parse(text) : NULL;
    free(text);
    CHECK(root);
    CHECK(strstr(cJSON_GetObjectItem(root, "@schema")->valuestring, "markups-schema-v1"));
    cJSON *list = cJSON_GetObjectItem(root, "markups");
    CHECK_EQ(cJSON_GetArraySize(list), 3); /* one curve per branch */
    cJSON *m;
    cJSON_ArrayForEach(m, list)
    {
        CHECK(!strcmp(cJSON_GetObjectItem(m, "type")->valuestring, "Curve"));
        CHECK(!strcmp(cJSON_GetObjectItem(m, "coordinateSystem")->valuestring, "RAS"));
        int ncp = cJSON_GetArraySize(cJSON_GetObjectItem(m, "controlPoints"));
        cJSON *meas = cJSON_GetArrayItem(cJSON_GetObjectItem(m, "measurements"), 0);
        CHECK(meas && !strcmp(cJSON_GetObjectItem(meas, "name")->valuestring, "Radius"));
        CHECK(!strcmp(cJSON_GetObjectItem(meas, "units")->valuestring, "mm"));
        CHECK_EQ(cJSON_GetArraySize(cJSON_GetObjectItem(meas, "controlPointValues")), ncp);
        CHECK(ncp >= 2);
    }
    cJSON *p0 = cJSON_GetObjectItem(
        cJSON_GetArrayItem(cJSON_GetObjectItem(cJSON_GetArrayItem(list, 0), "controlPoints"), 0),
        "position");
    CHECK_NEAR(cJSON_GetArrayItem(p0, 0)->valuedouble, -10, 1e-9);
    CHECK_NEAR(cJSON_GetArrayItem(p0, 1)->valuedouble, -5, 1e-9);
    cJSON_Delete(root);
    /* read back as seeds: LPS again */
    double *xyz = NULL;
    size_t n = 0;
    CHECK_OK(ctx, tt_markups_read_points(ctx, path, &xyz, &n));
    size_t expect = 0;
    for (size_t i = 0; i < tt_tree_segment_count(t); i++)
        expect += tt_tree_segments(t)[i].count;
    CHECK_EQ(n, expect); /* every control point of every curve */
    CHECK_NEAR(xyz[0], 10, 1e-9);
    CHECK_NEAR(xyz[1], 5, 1e-9);
    CHECK_NEAR(xyz[2], 0, 1e-9);
    tt_free(ctx, xyz);
    /* a point list as Slicer saves it, in RAS and in LPS: the same seed */
    const char *ras = tt_test_tmp("seed_ras.mrk.json"), *lps = tt_test_tmp("seed_lps.mrk.json");
    CHECK(tt_test_write_text(ras, "{\"@schema\": \"x\", \"markups\": [{\"type\": \"Fiducial\", "
                                  "\"coordinateSystem\": \"RAS\", \"controlPoints\": [{\"id\": \"1\","
                                  " \"position\": [-12.5, 40.0, 7.25], \"positionStatus\": "
                                  "\"defined\"}]}]}"));
    CHECK(tt_test_write_text(lps, "{\"markups\": [{\"type\": \"Fiducial\", \"coordinateSystem\": "
                                  "\"LPS\", \"controlPoints\": [{\"position\": [12.5, -40.0, "
                                  "7.25]}]}]}"));
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "extract", "extract"));
    double a[3], b[3];
    CHECK_OK(ctx, tt_params_set(ctx, p, "seed", ras));
    CHECK(tt_params_point(p, "seed", a));
    CHECK_OK(ctx, tt_params_set(ctx, p, "seed", lps));
    CHECK(tt_params_point(p, "seed", b));
    for (int k = 0; k < 3; k++)
        CHECK_NEAR(a[k], b[k], 1e-12);
    CHECK_NEAR(a[0], 12.5, 1e-12);
    CHECK_NEAR(a[1], -40, 1e-12);
    /* a file that is not markups: the message names it */
    const char *junk = tt_test_tmp("junk.mrk.json");
    CHECK(tt_test_write_text(junk, "{\"points\": []}"));
    CHECK(tt_params_set(ctx, p, "seed", junk) != TT_OK);
    CHECK(strstr(tt_context_message(ctx), "junk.mrk.json") &&
          strstr(tt_context_message(ctx), "--seed"));
    CHECK(tt_params_set(ctx, p, "seed", tt_test_tmp("missing.mrk.json")) == TT_ERR_IO);
    tt_params_destroy(p);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* Distance from p to the polyline of a segment's cross-section centres. */
static double to_polyline(const tt_section *s, uint32_t n, const double p[3])
{
    double best = INFINITY;
    for (uint32_t j = 0; j < n; j++) {
        const double *a = s[j].c, *b = s[j + (j + 1 < n)].c;
        double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ap[3], t = 0, L = 0;
        for (int k = 0; k < 3; k++) {
            ap[k] = p[k] - a[k];
            t += ap[k] * ab[k];
            L += ab[k] * ab[k];
        }
        t = L > 0 ? fmin(1, fmax(0, t / L)) : 0;
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += (ap[k] - t * ab[k]) * (ap[k] - t * ab[k]);
        best = fmin(best, sqrt(d));
    }
    return best;
}

/* centerlines.vtp's GroupIds name the surface's SegmentId: tubetree run on the
 * phantom's tree (preparation re-cuts it, so the written fit-target tree and
 * the tiled tree number their segments differently).  Around every tract lie
 * faces labelled with its GroupId (within 1.5 of its largest radius + 1 mm of
 * its centreline), and the faces of each group used lie around the group's
 * tracts (>= 90 % of them). */
TEST(centerlines_group_ids_label_the_tract_faces)
{
    tt_context *ctx = tt_context_create(NULL);
    const char *ph = tt_test_tmp("ph"), *out = tt_test_tmp("out");
    char cmd[4200], path[4200];
    snprintf(cmd, sizeof cmd, "phantom -q --size 120,120,96 --random-seed 3 -o '%s'", ph);
    CHECK(tt_test_tubetree(cmd) == 0);
    snprintf(path, sizeof path, "%s/truth.swc", ph);
    tt_params *p = NULL;
    tt_job *job = NULL;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, NULL, NULL));
    CHECK_OK(ctx, tt_params_set(ctx, p, "level", "1"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "preview", "false"));
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_OK(ctx, tt_run(ctx, p, path, out, 0, job));
    const tt_tree *fit = tt_job_fit_tree(job);
    CHECK(fit != tt_job_tree(job)); /* preparation made a tree of its own */
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_CENTERLINES_VTP);
    size_t ng = 0, ns = 0;
    double *gid = array(ctx, path, "GroupIds", &ng, NULL);
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_SURFACE_VTP);
    double *sid = array(ctx, path, "SegmentId", &ns, NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK(gid && sid);
    CHECK_OK(ctx, tt_import_mesh(ctx, path, &m, NULL));
    CHECK_EQ(ns, m.face_count);
    double *cen = malloc(3 * m.face_count * sizeof *cen);
    unsigned char *used = calloc(m.face_count, 2); /* [0, n): group used, [n, 2n): covered */
    CHECK(cen && used);
    for (size_t f = 0; f < m.face_count; f++)
        for (int a = 0; a < 3; a++) {
            double c = 0;
            for (unsigned k = 0; k < m.face_size; k++)
                c += m.points[3 * m.faces[m.face_size * f + k] + a];
            cen[3 * f + a] = c / m.face_size;
        }
    /* the tracts in the writer's order: each leaf's chain root -> leaf */
    size_t nseg = tt_tree_segment_count(fit), l = 0, lonely = 0, tracts = 0, none = 0;
    const tt_segment *g = tt_tree_segments(fit);
    const tt_section *s = tt_tree_sections(fit);
    int32_t chain[4096];
    for (size_t i = 0; i < nseg; i++) {
        if (g[i].first_child >= 0)
            continue;
        size_t depth = 0;
        for (int32_t q = (int32_t)i; q >= 0 && depth < 4096; q = g[q].parent)
            chain[depth++] = q;
        while (depth-- > 0) {
            CHECK(l < ng);
            const tt_segment *h = &g[chain[depth]];
            int32_t group = (int32_t)gid[l++];
            if (group < 0) { /* a branch preparation removed: no faces */
                none++;
                continue;
            }
            double rmax = 0;
            for (uint32_t j = 0; j < h->count; j++)
                rmax = fmax(rmax, s[h->first + j].r);
            size_t near = 0;
            for (size_t f = 0; f < m.face_count; f++) {
                if ((int32_t)sid[f] != group)
                    continue;
                used[f] = 1;
                if (to_polyline(s + h->first, h->count, cen + 3 * f) <= 1.5 * rmax + 1.0) {
                    near++;
                    used[m.face_count + f] = 1;
                }
            }
            tracts++;
            lonely += near == 0;
        }
    }
    size_t in_groups = 0, covered = 0;
    for (size_t f = 0; f < m.face_count; f++) {
        in_groups += used[f];
        covered += used[m.face_count + f];
    }
    printf("centerline groups: %zu tracts (%zu fit segments, %zu tiled), %zu without faces of "
           "their GroupId near, %zu without a group; %zu of %zu faces of the groups used lie "
           "around their tracts\n", tracts, nseg, tt_tree_segment_count(tt_job_tree(job)), lonely,
           none, covered, in_groups);
    CHECK_EQ(l, ng);
    CHECK(tracts > 10);
    CHECK_EQ(lonely, 0);
    CHECK(covered >= 0.9 * (double)in_groups && in_groups > m.face_count / 2);
    CHECK(none * 4 < tracts + none);
    free(cen);
    free(used);
    tt_mesh_free(&m);
    tt_free(ctx, gid);
    tt_free(ctx, sid);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}
