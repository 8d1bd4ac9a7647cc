/* bench_fidelity: how close the surface is to the ideal surface (the union
 * of round cones of the INPUT tree), per case, relative to the local radius.
 *
 *   bench_fidelity [--no-verify] [--fit-prepared] [shared-data-dir]
 *   bench_fidelity --two-way [N2 N3]   only the two-way figures (two_way())
 *
 * The tree is prepared for each surface: level 0 with tt_prepare's default
 * verification of the base mesh, level 2 verifying the plain subdivided surface
 * (as the pipeline's prepare stage does); --no-verify: the geometric rules
 * only (the figures before verification existed).  Level 2 is fitted to the
 * fit target of tt_prepare_with_target (the cleaned input, every branch of
 * it), as the pipeline's subdivide stage does; --fit-prepared:
 * to the prepared tree's own round cones (the figures before the target).
 * Env FIT_BLEND_END / FIT_MAX_STEP override those tt_subdivide_options.
 *
 * Per case and mesh: tube vertices (farther than 2 joint radii from every
 * joint centre) mean and p95 of |d| / r, joint vertices p95, and the number of
 * self-intersecting face pairs; a second line gives the same figures against
 * the fit target (the cleaned input).
 * Meshes: level 0 (tt_tile of the prepared
 * tree, ring_scale 1) and, when the subdivision module is built, level 2
 * (tile with tt_ring_scale_for_limit(), tt_subdivide with the default fit to
 * the fit target's ideal surface).  The mesh-producing step is make_mesh().
 * Targets (issue 3, after subdivision): tube mean <= 2 %, p95 <= 5 %, joint
 * p95 <= 15 %. */
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint.h"
#include "../prepare_fixture.h"
#include "../joint_fixture.h"
#include "twoway.h"
#ifndef TT_MESHER_ONLY
#include "tubetree/modules.h"
#endif

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PI 3.14159265358979323846

/* The one place a mesh is made from a prepared tree (fit: the tree the
 * level > 0 surface is fitted to). */
static tt_status make_mesh(tt_context *ctx, const tt_tree *prepared, const tt_tree *fit, int level,
                           tt_mesh *out)
{
    tt_tile_options to;
    tt_tile_options_default(&to);
#ifndef TT_MESHER_ONLY
    if (level > 0) {
        to.ring_scale = tt_ring_scale_for_limit();
        tt_mesh base;
        tt_mesh_init(&base);
        tt_status st = tt_tile(ctx, prepared, &to, &base, NULL);
        if (!st) {
            tt_subdivide_options so;
            tt_subdivide_options_default(&so);
            so.level = level;
            if (getenv("FIT_BLEND_END")) /* experiments: the fit's blend and step */
                so.fit_blend_end = atof(getenv("FIT_BLEND_END"));
            if (getenv("FIT_MAX_STEP"))
                so.fit_max_step = atof(getenv("FIT_MAX_STEP"));
            st = tt_subdivide(ctx, &base, fit, &so, out, NULL);
        }
        tt_mesh_free(&base);
        return st;
    }
#else
    (void)fit;
    if (level > 0)
        return TT_ERR_UNSUPPORTED;
#endif
    return tt_tile(ctx, prepared, &to, out, NULL);
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double p95(double *v, size_t n)
{
    if (!n)
        return NAN;
    qsort(v, n, sizeof *v, cmp);
    return v[(size_t)floor(0.95 * (double)(n - 1))];
}

/* Coverage: input leaf ends inside the prepared tree's round cones (a leaf
 * or subtree that preparation dropped leaves its end outside). */
static void leaf_tips(tt_context *ctx, const tt_tree *input, const tt_tree *prepared, size_t *kept,
                      size_t *all)
{
    *kept = *all = 0;
    tt_ideal *id;
    if (tt_ideal_create(ctx, prepared, &id))
        return;
    const tt_segment *g = tt_tree_segments(input);
    const tt_section *q = tt_tree_sections(input);
    for (size_t i = 0; i < tt_tree_segment_count(input); i++) {
        if (g[i].first_child >= 0)
            continue;
        const tt_section *e = &q[g[i].first + g[i].count - 1];
        (*all)++;
        *kept += tt_ideal_distance(id, e->c, NULL) <= 0.5 * e->r;
    }
    tt_ideal_destroy(id);
}

/* Distances of the mesh's vertices to the ideal surface of `tree`, relative
 * to the local radius: tube mean / p95 and joint p95 (joint: within 2 joint
 * radii of a joint centre), in %.  0 on success. */
typedef struct zones {
    double tube_mean, tube_p95, joint_p95;
    size_t joint_vertices;
} zones;

static int measure_zones(tt_context *ctx, const tt_mesh *m, const tt_tree *tree, zones *z)
{
    tt_ideal *id;
    if (tt_ideal_create(ctx, tree, &id))
        return -1;
    double *tube = malloc((m->point_count + 1) * sizeof *tube), *joint = malloc((m->point_count + 1) * sizeof *joint);
    if (!tube || !joint) {
        free(tube);
        free(joint);
        tt_ideal_destroy(id);
        return -1;
    }
    size_t nt = 0, nj = 0;
    double sum = 0;
    for (size_t i = 0; i < m->point_count; i++) {
        tt_ideal_info info;
        double d = tt_ideal_distance(id, &m->points[3 * i], &info);
        double rel = fabs(d) / info.radius;
        if (info.joint_distance < 2.0 * info.joint_radius)
            joint[nj++] = rel;
        else {
            tube[nt++] = rel;
            sum += rel;
        }
    }
    z->tube_mean = nt ? 100 * sum / (double)nt : NAN;
    z->tube_p95 = 100 * p95(tube, nt);
    z->joint_p95 = 100 * p95(joint, nj);
    z->joint_vertices = nj;
    free(tube);
    free(joint);
    tt_ideal_destroy(id);
    return 0;
}

/* Figures against the input tree (every branch it has), then against the
 * fit target (the cleaned input: radius jumps lowered, sub-voxel noise
 * smoothed). */
static void measure(tt_context *ctx, const char *name, const tt_tree *input, const tt_tree *prepared,
                    const tt_tree *fit, int level)
{
    tt_mesh m;
    tt_mesh_init(&m);
    clock_t c0 = clock();
    tt_status st = make_mesh(ctx, prepared, fit, level, &m);
    if (st) {
        printf("%-22s L%d  (no mesh: %s)\n", name, level,
               st == TT_ERR_UNSUPPORTED ? "subdivision not built" : tt_context_message(ctx));
        return;
    }
    double secs = (double)(clock() - c0) / CLOCKS_PER_SEC;
    zones zi, zk;
    if (measure_zones(ctx, &m, input, &zi) || measure_zones(ctx, &m, fit, &zk)) {
        printf("%s: %s\n", name, tt_context_message(ctx));
        tt_mesh_free(&m);
        return;
    }
    size_t si = 0;
    tt_mesh_self_intersections_(ctx, &m, &si);
    tt_mesh_report rep;
    tt_check_options co = {0};
    tt_mesh_check(ctx, &m, &co, &rep);
    printf("%-22s L%d  faces %8zu  tube mean %6.2f %%  p95 %6.2f %%  joint p95 %6.2f %% (%zu v)  "
           "selfint %zu  manifold %d comps %zu  (%.2f s)\n",
           name, level, m.face_count, zi.tube_mean, zi.tube_p95, zi.joint_p95, zi.joint_vertices, si,
           rep.manifold, rep.components, secs);
    printf("%-22s L%d  vs fit target: tube mean %6.2f %%  p95 %6.2f %%  joint p95 %6.2f %% (%zu v)\n",
           name, level, zk.tube_mean, zk.tube_p95, zk.joint_p95, zk.joint_vertices);
    tw_figures tw;
    if (!tw_measure(ctx, &m, input, 0.25, &tw))
        printf("%-22s L%d  two-way vs the input: samples->mesh tube p95 %6.2f %% (max %6.2f %%)  "
               "joint p95 %6.2f %% (max %6.2f %%), %zu samples\n",
               name, level, tw.s_tube_p95, tw.s_tube_max, tw.s_joint_p95, tw.s_joint_max,
               tw.samples);
    tt_mesh_free(&m);
}

static int no_verify;    /* --no-verify: tt_prepare's geometric rules only */
static int fit_prepared; /* --fit-prepared: fit to the prepared tree, not the fit target */

/* Prepared for the surface of `level`: verification of the base mesh (level
 * 0) or of the subdivided surface (the pipeline's prepare stage does the same). */
static tt_status prepare_for(tt_context *ctx, const tt_tree *t, int level, tt_tree **p,
                             tt_tree **fit, tt_prepare_stats *ps)
{
    tt_prepare_options po;
    tt_prepare_options_default(&po);
    if (no_verify)
        po.verify_rounds = 0;
#ifndef TT_MESHER_ONLY
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = level;
    tt_status st = tt_prepare_for_surface(ctx, t, &po, &so, p, fit, ps);
#else
    (void)level;
    tt_status st = tt_prepare_with_target(ctx, t, &po, p, fit, ps);
#endif
    if (!st && fit_prepared) {
        tt_tree_destroy(*fit);
        st = tt_tree_clone(ctx, *p, fit);
        if (st) {
            tt_tree_destroy(*p);
            *p = NULL;
        }
    }
    return st;
}

static void run_case(tt_context *ctx, const char *name, tt_tree *t)
{
    if (!t) {
        printf("%s: could not build: %s\n", name, tt_context_message(ctx));
        return;
    }
    tt_tree *p, *fit;
    tt_prepare_stats ps;
    if (prepare_for(ctx, t, 0, &p, &fit, &ps)) {
        printf("%s: prepare failed: %s\n", name, tt_context_message(ctx));
        tt_tree_destroy(t);
        return;
    }
    for (int level = 0; level <= 2; level += 2) {
        if (level > 0) {
            tt_tree_destroy(p);
            tt_tree_destroy(fit);
            p = fit = NULL;
            if (prepare_for(ctx, t, level, &p, &fit, &ps)) {
                printf("%s: prepare failed: %s\n", name, tt_context_message(ctx));
                break;
            }
        }
        printf("%-22s prepared L%d: %zu -> %zu segments, %zu -> %zu sections; skipped %zu, merged "
               "%zu, dropped %zu, moved %zu, bend+ %zu, uncrossed %zu, radius %zu, spikes %zu, dup "
               "%zu; verify rounds %zu, widened %zu, removed %zu\n",
               name, level, ps.segments_in, ps.segments_out, ps.sections_in, ps.sections_out,
               ps.child_sections_skipped, ps.joints_merged, ps.short_leaves_removed,
               ps.parallel_siblings, ps.bend_sections_added, ps.crossing_sections_removed,
               ps.radius_jumps, ps.sharp_turns, ps.duplicate_points, ps.verify_rounds,
               ps.joints_widened, ps.branches_removed);
        size_t kept, all;
        leaf_tips(ctx, t, p, &kept, &all);
        printf("%-22s L%d  leaf ends kept %zu of %zu\n", name, level, kept, all);
        measure(ctx, name, t, p, fit, level);
    }
    tt_clear_warnings(ctx);
    tt_tree_destroy(p);
    tt_tree_destroy(fit);
    tt_tree_destroy(t);
}

static tt_tree *polyline(tt_context *ctx, size_t n, const tt_section *s)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t) || tt_tree_add_segment(ctx, t, -1, n, s, NULL)) {
        tt_tree_destroy(t);
        return NULL;
    }
    return t;
}

static tt_tree *arc(tt_context *ctx, double R, double r)
{
    tt_section s[400];
    size_t n = 0;
    for (int i = 0; i < 40; i++, n++)
        s[n] = (tt_section){{-20 + 0.5 * i, 0, 0}, r};
    for (int i = 0; i <= 100; i++, n++) {
        double a = PI / 2 * i / 100.0;
        s[n] = (tt_section){{R * sin(a), R - R * cos(a), 0}, r};
    }
    for (int i = 1; i <= 40; i++, n++)
        s[n] = (tt_section){{R, R + 0.5 * i, 0}, r};
    return polyline(ctx, n, s);
}


/* The family of the clean-surface guarantee (tests/prepare_fixture.h: random
 * trees that meet the preconditions, up to 6 children, branch angles up to
 * 150 degrees, tight bends, radius jumps): n trees at level 2, against the
 * input and against the fit target — the median and the worst tree of each
 * figure (FIDELITY_TREES=1 in the environment: a line per tree). */
static void guarantee_family(tt_context *ctx, size_t n)
{
#ifndef TT_MESHER_ONLY
    /* per tree: [0] against the input, [1] against the fit target */
    double *v[2][3];
    int ok = 1;
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 3; b++)
            ok &= (v[a][b] = malloc(n * sizeof(double))) != NULL;
    size_t used = 0, selfint = 0, kept = 0, all = 0;
    for (uint64_t seed = 1; ok && used < n && seed <= 50 * n; seed++) {
        tt_tree *t = guarantee_tree(ctx, seed), *p = NULL, *fit = NULL;
        if (!t)
            continue;
        tt_prepare_stats ps;
        tt_mesh m;
        tt_mesh_init(&m);
        zones z[2];
        if (!prepare_for(ctx, t, 2, &p, &fit, &ps) && !make_mesh(ctx, p, fit, 2, &m) &&
            !measure_zones(ctx, &m, t, &z[0]) && !measure_zones(ctx, &m, fit, &z[1])) {
            size_t si = 0, k, a;
            tt_mesh_self_intersections_(ctx, &m, &si);
            leaf_tips(ctx, t, p, &k, &a);
            selfint += si, kept += k, all += a;
            if (getenv("FIDELITY_TREES")) /* one line per tree */
                printf("  seed %3llu%s: vs input tube p95 %6.2f joint p95 %6.2f, vs fit target %6.2f "
                       "/ %6.2f %%, leaf ends %zu of %zu; removed %zu, merged %zu, moved %zu, "
                       "short leaves %zu, widened %zu\n",
                       (unsigned long long)seed, seed % 2 ? " (radius jumps)" : "               ",
                       z[0].tube_p95, z[0].joint_p95, z[1].tube_p95, z[1].joint_p95, k, a,
                       ps.branches_removed, ps.joints_merged, ps.parallel_siblings,
                       ps.short_leaves_removed, ps.joints_widened);
            for (int w = 0; w < 2; w++) {
                v[w][0][used] = z[w].tube_mean;
                v[w][1][used] = z[w].tube_p95;
                v[w][2][used] = z[w].joint_vertices ? z[w].joint_p95 : 0.0;
            }
            used++;
        }
        tt_mesh_free(&m);
        tt_tree_destroy(p);
        tt_tree_destroy(fit);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    for (int w = 0; w < 2 && used; w++) {
        for (int b = 0; b < 3; b++)
            qsort(v[w][b], used, sizeof(double), cmp);
        printf("guarantee family, %zu trees, L2 vs %-10s (median / worst tree): tube mean %.2f / "
               "%.2f %%  p95 %.2f / %.2f %%  joint p95 %.2f / %.2f %%\n",
               used, w ? "fit target" : "the input", v[w][0][used / 2], v[w][0][used - 1],
               v[w][1][used / 2], v[w][1][used - 1], v[w][2][used / 2], v[w][2][used - 1]);
    }
    printf("guarantee family: selfint %zu, leaf ends kept %zu of %zu\n", selfint, kept, all);
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 3; b++)
            free(v[a][b]);
#else
    (void)ctx;
    (void)n;
#endif
}

/* Both directions (twoway.h) at levels 2 and 3 on the guarantee family
 * (n2 / n3 trees) and on three random 300-slab trees of radii 0.3..5 mm:
 * mesh vertices -> the input's round-cone union and points sampled on that
 * union -> the mesh, tube and joint p95 in % of the radius, median and
 * worst tree.  Targets (issue 15): level 2 tube <= 3 %, joint <= 10 %;
 * level 3 tube <= 0.5 %, joint <= 2 % (both directions). */
static void two_way(tt_context *ctx, size_t n2, size_t n3)
{
#ifndef TT_MESHER_ONLY
    for (int level = 2; level <= 3; level++) {
        size_t n = level == 2 ? n2 : n3, used = 0, removed = 0;
        const size_t nr = 3, all = n + nr;
        double *v[4];
        int ok = 1;
        for (int k = 0; k < 4; k++)
            ok &= (v[k] = malloc((all + 1) * sizeof(double))) != NULL;
        double worst_s[2] = {0, 0};
        char worst_name[2][64] = {"", ""};
        for (uint64_t seed = 1, r = 0; ok && (used < n || r < nr) && seed <= 50 * n + 10; ) {
            tt_tree *t;
            char name[64];
            if (used < n) {
                t = guarantee_tree(ctx, seed);
                snprintf(name, sizeof name, "guarantee seed %llu", (unsigned long long)seed);
                seed++;
                if (!t)
                    continue;
            } else {
                tt_random_tree_options ro;
                tt_random_tree_options_default(&ro);
                ro.seed = ++r;
                ro.target_slabs = 300;
                ro.min_radius = 0.3;
                ro.max_radius = 5;
                t = NULL;
                snprintf(name, sizeof name, "random 300 seed %llu r 0.3-5", (unsigned long long)r);
                if (tt_tree_random(ctx, &ro, &t))
                    continue;
            }
            tt_tree *p = NULL, *fit = NULL;
            tt_prepare_stats ps;
            tt_mesh m;
            tt_mesh_init(&m);
            tw_figures f;
            if (!prepare_for(ctx, t, level, &p, &fit, &ps) && !make_mesh(ctx, p, fit, level, &m) &&
                !tw_measure(ctx, &m, t, 0.25, &f)) {
                size_t i = used;
                v[0][i] = f.v_tube_p95, v[1][i] = f.v_joint_p95;
                v[2][i] = f.s_tube_p95, v[3][i] = f.s_joint_p95;
                for (int z = 0; z < 2; z++)
                    if ((z ? f.s_joint_p95 : f.s_tube_p95) > worst_s[z]) {
                        worst_s[z] = z ? f.s_joint_p95 : f.s_tube_p95;
                        snprintf(worst_name[z], sizeof worst_name[z], "%s", name);
                    }
                removed += ps.branches_removed;
                used++;
                if (getenv("FIDELITY_TREES"))
                    printf("  L%d %-30s faces %7zu  vertices->union tube %6.2f joint %6.2f %%  "
                           "samples->mesh tube %6.2f joint %6.2f %% (max %5.1f / %5.1f %%, %zu "
                           "samples, %zu farther than 0.5 r)  branches removed %zu, short "
                           "leaves %zu, merged %zu\n",
                           level, name, m.face_count, f.v_tube_p95, f.v_joint_p95, f.s_tube_p95,
                           f.s_joint_p95, f.s_tube_max, f.s_joint_max, f.samples, f.s_far,
                           ps.branches_removed, ps.short_leaves_removed, ps.joints_merged);
            } else {
                printf("  L%d %s: %s\n", level, name, tt_context_message(ctx));
                if (used >= n)
                    used++; /* a random tree that failed: counted as tried */
            }
            tt_mesh_free(&m);
            tt_tree_destroy(p);
            tt_tree_destroy(fit);
            tt_tree_destroy(t);
            tt_clear_warnings(ctx);
            if (used >= n && r >= nr)
                break;
        }
        if (used) {
            for (int k = 0; k < 4; k++)
                qsort(v[k], used, sizeof(double), cmp);
            const double tt = level == 2 ? 3 : 0.5, tj = level == 2 ? 10 : 2;
            printf("two-way L%d, %zu trees (median / worst): vertices->union tube p95 %.2f / %.2f %%, "
                   "joint p95 %.2f / %.2f %%; samples->union->mesh tube p95 %.2f / %.2f %%, joint "
                   "p95 %.2f / %.2f %% (targets tube <= %g %%, joint <= %g %%: %s); branches "
                   "removed %zu; worst tube %s, worst joint %s\n",
                   level, used, v[0][used / 2], v[0][used - 1], v[1][used / 2], v[1][used - 1],
                   v[2][used / 2], v[2][used - 1], v[3][used / 2], v[3][used - 1], tt, tj,
                   v[2][used - 1] <= tt && v[3][used - 1] <= tj && v[0][used - 1] <= tt &&
                           v[1][used - 1] <= tj
                       ? "met on every tree"
                       : "not met",
                   removed, worst_name[0], worst_name[1]);
            fflush(stdout);
        }
        for (int k = 0; k < 4; k++)
            free(v[k]);
    }
#else
    (void)ctx;
    (void)n2;
    (void)n3;
#endif
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--two-way")) { /* only the two-way figures */
        tt_context *c2 = tt_context_create(NULL);
        two_way(c2, argc > 2 ? (size_t)atoi(argv[2]) : 25, argc > 3 ? (size_t)atoi(argv[3]) : 10);
        tt_context_destroy(c2);
        return 0;
    }
    while (argc > 1 && (!strcmp(argv[1], "--no-verify") || !strcmp(argv[1], "--fit-prepared"))) {
        if (!strcmp(argv[1], "--no-verify"))
            no_verify = 1;
        else
            fit_prepared = 1;
        argc--;
        argv++;
    }
    tt_context *ctx = tt_context_create(NULL);
    tt_section st[101];
    for (int i = 0; i <= 100; i++)
        st[i] = (tt_section){{0, 0, 0.5 * i}, 2};
    run_case(ctx, "straight r2", polyline(ctx, 101, st));
    run_case(ctx, "curved R10r", arc(ctx, 20, 2));
    run_case(ctx, "curved R2r", arc(ctx, 4, 2));
    run_case(ctx, "bifurcation Y 2x30", star(ctx, 30, 2, 2, 1.5));
    run_case(ctx, "bifurcation T 90", main_and_side(ctx, 90, 1, 2, 1.2));
    run_case(ctx, "bifurcation 45 side", main_and_side(ctx, 45, 1, 2, 1));
    run_case(ctx, "trifurcation 3x45", star(ctx, 45, 3, 2, 1.2));
    run_case(ctx, "trifurcation main+2", main_and_side(ctx, 60, 2, 2, 1));
    if (getenv("FIDELITY_CASES_ONLY"))
        return 0;
    for (uint64_t seed = 1; seed <= 3; seed++) {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.seed = seed;
        ro.target_slabs = 300;
        tt_tree *t = NULL;
        char name[64];
        snprintf(name, sizeof name, "random seed %llu", (unsigned long long)seed);
        if (!tt_tree_random(ctx, &ro, &t))
            run_case(ctx, name, t);
    }
    guarantee_family(ctx, 25);
    two_way(ctx, 25, 10);
#ifndef TT_MESHER_ONLY
    const char *dir = argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT;
    const char *files[] = {"simvascular-demo-centerlines.vtp", "simvascular-rom-centerlines.vtp"};
    for (int f = 0; f < 2; f++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/centerlines/%s", dir, files[f]);
        tt_tree *t;
        if (tt_vmtk_read(ctx, path, NULL, 0, &t)) {
            printf("%s: skipped (%s)\n", files[f], tt_context_message(ctx));
            continue;
        }
        tt_tree_scale(t, 10); /* cm -> mm */
        run_case(ctx, f ? "SimVascular rom" : "SimVascular demo", t);
    }
#else
    (void)argc;
    (void)argv;
#endif
    /* the index: 10^6 queries on a 10^4-slab random tree */
    {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.seed = 7;
        ro.target_slabs = 10000;
        tt_tree *t;
        tt_ideal *id;
        if (!tt_tree_random(ctx, &ro, &t) && !tt_ideal_create(ctx, t, &id)) {
            const tt_section *sec = tt_tree_sections(t);
            size_t ns = tt_tree_section_count(t);
            unsigned r = 12345;
            double acc = 0;
            clock_t c0 = clock();
            for (int q = 0; q < 1000000; q++) {
                r = r * 1103515245u + 12345u;
                const tt_section *c = &sec[(r >> 8) % ns];
                double p[3];
                for (int k = 0; k < 3; k++) {
                    r = r * 1103515245u + 12345u;
                    p[k] = c->c[k] + (((r >> 8) & 0xffff) / 65536.0 - 0.5) * 6 * c->r;
                }
                tt_ideal_info info;
                acc += tt_ideal_distance(id, p, &info);
            }
            printf("ideal surface: 10^6 queries (with joint distance) on %zu slabs: %.2f s (checksum %.3g)\n",
                   tt_tree_slab_count(t), (double)(clock() - c0) / CLOCKS_PER_SEC, acc);
            tt_ideal_destroy(id);
            /* the self-intersection test on its base mesh and on level 2 */
            for (int level = 0; level <= 2; level += 2) {
                tt_mesh m;
                tt_mesh_init(&m);
                if (!make_mesh(ctx, t, t, level, &m)) {
                    size_t n = 0;
                    clock_t c1 = clock();
                    tt_mesh_self_intersections_(ctx, &m, &n);
                    printf("self-intersection test, level %d: %zu faces in %.2f s (%zu pairs; unprepared tree)\n",
                           level, m.face_count, (double)(clock() - c1) / CLOCKS_PER_SEC, n);
                }
                tt_mesh_free(&m);
            }
            tt_tree_destroy(t);
        }
    }
    tt_context_destroy(ctx);
    return 0;
}
