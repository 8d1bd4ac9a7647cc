/* The fit's target is the input geometry (tt_prepare_with_target), not the
 * prepared tree's round cones: the pipeline (prepare -> tile -> subdivide)
 * measured against the INPUT tree's ideal surface, and the level-2 surfaces
 * it fits stay free of self-intersections. */
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../prepare_fixture.h"

#include <stdlib.h>

#define PI 3.14159265358979323846

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* bench_fidelity's "bifurcation Y 2x30": a root along +z (r 2), two children
 * at 30 degrees (r 1.5), all sampled every 0.5 mm. */
static tt_tree *y_tree(tt_context *ctx)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    tt_section s[61];
    for (int i = 0; i <= 60; i++)
        s[i] = (tt_section){{0, 0, 0.5 * i}, 2};
    int32_t root;
    int bad = tt_tree_add_segment(ctx, t, -1, 61, s, &root) != TT_OK;
    for (int k = 0; k < 2 && !bad; k++) {
        double a = (k ? -30 : 30) * PI / 180;
        for (int i = 1; i <= 60; i++)
            s[i - 1] = (tt_section){{sin(a) * 0.5 * i, 0, 30 + cos(a) * 0.5 * i}, 1.5};
        bad = tt_tree_add_segment(ctx, t, root, 60, s, NULL) != TT_OK;
    }
    if (bad) {
        tt_tree_destroy(t);
        return NULL;
    }
    return t;
}

/* The pipeline's level-2 surface of a Y against the input's ideal surface:
 * no bulge — at most 10 of its ~200 joint vertices lie more than 5 % of the
 * local radius OUTSIDE (2-4 measured) — joint p95 <= 15 % (issue 3's joint
 * target; 8.5-13.5 % measured, the rest is the crotch, inside) and tube p95 <=
 * 1 % (issue 4's).  Fitted to the prepared tree's round cones instead (the
 * first child cone runs from the joint centre at the parent's radius to the
 * first kept child section: a bulge on the flanks), 30 to 60 joint vertices
 * lie outside by more than 5 % and the joint p95 is 15.5-19.7 %.  The job
 * hands the target from prepare to subdivide and drops it with a new
 * prepared tree. */
TEST(fit_target_y_joint_p95_vs_input)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx), *input = NULL;
    CHECK(t);
    CHECK_OK(ctx, tt_tree_clone(ctx, t, &input));
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "prepare", "subdivide"));
    tt_job *job;
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    tt_job_set_raw_tree(job, t);
    CHECK_OK(ctx, tt_pipeline_run(ctx, p, "prepare", "subdivide", job));
    const tt_tree *fit = tt_job_fit_tree(job);
    CHECK(fit != tt_job_tree(job));
    CHECK_EQ(tt_tree_section_count(fit), tt_tree_section_count(input));
    const tt_mesh *m = tt_job_final_mesh(job);
    CHECK(m && m->face_count > 0);
    tt_fidelity f;
    CHECK_OK(ctx, tt_measure_fidelity(ctx, m, input, TT_JOINT_ZONE, &f));
    printf("Y 2x30 level 2 vs input: tube p95 %.2f %%, joint p95 %.2f %% (%zu joint vertices)\n",
           100 * f.tube_p95, 100 * f.joint_p95, f.joint_vertices);
    CHECK(f.joint_vertices > 100);
    tt_ideal *id;
    CHECK_OK(ctx, tt_ideal_create(ctx, input, &id));
    size_t bulge = 0;
    for (size_t i = 0; i < m->point_count; i++) {
        tt_ideal_info info;
        double d = tt_ideal_distance(id, &m->points[3 * i], &info);
        bulge += info.joint_distance < TT_JOINT_ZONE * info.joint_radius && d > 0.05 * info.radius;
    }
    tt_ideal_destroy(id);
    printf("joint vertices outside by > 5 %% r: %zu\n", bulge);
    CHECK_MSG(bulge <= 10, "%zu joint vertices bulge out of the input", bulge);
    CHECK_MSG(f.joint_p95 <= 0.15, "joint p95 %.2f %% vs the input", 100 * f.joint_p95);
    CHECK_MSG(f.tube_p95 <= 0.01, "tube p95 %.2f %% vs the input", 100 * f.tube_p95);
    size_t n = 1;
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_report rep;
    tt_check_options co = {0};
    CHECK_OK(ctx, tt_mesh_check(ctx, m, &co, &rep));
    CHECK(rep.closed || rep.oriented);
    /* a new prepared tree drops the target: the fit falls back to that tree */
    tt_job_set_tree(job, NULL);
    CHECK(tt_job_fit_tree(job) == tt_job_raw_tree(job));
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_tree_destroy(input);
    tt_context_destroy(ctx);
    return 0;
}

/* Random trees meeting the preconditions (tests/prepare_fixture.h), prepared
 * as the prepare stage does (verifying the plain level-2 surface), then
 * fitted to their fit target: no intersecting face pair, an oriented
 * 2-manifold, and the fit's own count of new pairs is 0 — the fit's guard
 * keeps what verification made clean, whatever the target.  Tube parts are
 * exact against the target (p95 <= 1 %), also where preparation lowered a
 * radius jump (every other tree): with a tube step limit of 0.1 r (the
 * default before) seeds 17, 35, 49 and 59 stayed 11-13 % off.  Against the
 * input, each tree's joint p95 is within issue 3's 15 % and their median
 * within 5 % (the target holds every input branch; restricted to the
 * branches preparation kept, the median was 19 % and the worst 49 %: the
 * missing cones buried the wall). */
TEST(fit_target_random_trees_clean_at_level2)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    size_t used = 0, moved = 0;
    double joint[15];
    for (uint64_t seed = 1; used < 15 && seed <= 300; seed++) {
        tt_tree *t = guarantee_tree(ctx, seed), *pt = NULL, *fit = NULL;
        if (!t)
            continue;
        used++;
        tt_prepare_stats ps;
        tt_prepare_options ro;
        tt_prepare_options_default(&ro);
        removal_policy(&ro);
        CHECK_OK(ctx, tt_prepare_for_surface(ctx, t, &ro, &so, &pt, &fit, &ps));
        CHECK_EQ(ps.self_intersections_left, 0);
        tt_mesh base, m;
        tt_mesh_init(&base);
        tt_mesh_init(&m);
        CHECK_OK(ctx, tt_tile(ctx, pt, &to, &base, NULL));
        tt_subdivide_stats ss;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, fit, &so, &m, &ss));
        CHECK(ss.fitted);
        moved += ss.moved_vertices;
        CHECK_EQ(ss.fit_new_intersections, 0);
        CHECK_MSG(ss.after_fit.tube_p95 <= 0.01, "seed %u: tube p95 %.2f %% against the fit target",
                  (unsigned)seed, 100 * ss.after_fit.tube_p95);
        size_t n = 1;
        CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
        CHECK_MSG(n == 0, "seed %u: %zu intersecting face pairs at level 2 fitted to the target",
                  (unsigned)seed, n);
        tt_mesh_report rep;
        tt_check_options co = {0};
        CHECK_OK(ctx, tt_mesh_check(ctx, &m, &co, &rep));
        CHECK(rep.manifold && rep.oriented);
        tt_fidelity f;
        CHECK_OK(ctx, tt_measure_fidelity(ctx, &m, t, TT_JOINT_ZONE, &f));
        joint[used - 1] = f.joint_vertices ? f.joint_p95 : 0.0;
        printf("seed %3u: joint p95 %5.2f %% against the input\n", (unsigned)seed,
               100 * joint[used - 1]);
        CHECK_MSG(joint[used - 1] <= 0.15, "seed %u: joint p95 %.2f %% against the input",
                  (unsigned)seed, 100 * joint[used - 1]);
        tt_mesh_free(&base);
        tt_mesh_free(&m);
        tt_tree_destroy(pt);
        tt_tree_destroy(fit);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("%zu trees clean at level 2 fitted to their targets (%zu vertices moved)\n", used,
           moved);
    CHECK_EQ(used, 15);
    CHECK(moved > 0);
    qsort(joint, used, sizeof *joint, cmp_double);
    printf("median joint p95 against the input %.2f %%\n", 100 * joint[used / 2]);
    CHECK(joint[used / 2] <= 0.05);
    tt_context_destroy(ctx);
    return 0;
}

/* Plain random trees (bench_fidelity's "random seed 1-3": 300 slabs,
 * crossings and crowded joints, not the guarantee's family) through
 * tt_prepare_for_surface, tiling and the fit, against the input: tube mean
 * within 1.5 % of the local radius (issue 3's target is 2 %).  The tiler's
 * bridges at widened joints lie up to 12 joint radii out; with the fit's
 * reach at 6 joint radii they stayed 0.3-0.9 r off and seed 2's tube mean
 * was 2.06 %. */
TEST(fit_target_crowded_random_trees_tube_mean)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    for (uint64_t seed = 1; seed <= 3; seed++) {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.seed = seed;
        ro.target_slabs = 300;
        tt_tree *t = NULL, *pt = NULL, *fit = NULL;
        CHECK_OK(ctx, tt_tree_random(ctx, &ro, &t));
        /* these trees' vessels cross each other (no precondition met): kept,
         * as the default keeps every vessel of >= 2 mm, seed 1 leaves 9002
         * pairs and the fit's guard holds the crossings back (tube mean
         * 10.8 %); removal ends them */
        tt_prepare_options ko;
        tt_prepare_options_default(&ko);
        removal_policy(&ko);
        CHECK_OK(ctx, tt_prepare_for_surface(ctx, t, &ko, &so, &pt, &fit, NULL));
        tt_mesh base, m;
        tt_mesh_init(&base);
        tt_mesh_init(&m);
        CHECK_OK(ctx, tt_tile(ctx, pt, &to, &base, NULL));
        CHECK_OK(ctx, tt_subdivide(ctx, &base, fit, &so, &m, NULL));
        tt_ideal *id; /* bench_fidelity's tube mean: of |d| / r off the joint zones */
        CHECK_OK(ctx, tt_ideal_create(ctx, t, &id));
        double sum = 0;
        size_t nt = 0;
        for (size_t i = 0; i < m.point_count; i++) {
            tt_ideal_info info;
            double d = tt_ideal_distance(id, &m.points[3 * i], &info);
            if (info.joint_distance < TT_JOINT_ZONE * info.joint_radius)
                continue;
            sum += fabs(d) / info.radius;
            nt++;
        }
        tt_ideal_destroy(id);
        CHECK(nt > 1000);
        printf("random seed %u: tube mean %.2f %% against the input (%zu vertices)\n",
               (unsigned)seed, 100 * sum / (double)nt, nt);
        CHECK_MSG(sum / (double)nt <= 0.015, "seed %u: tube mean %.2f %%", (unsigned)seed,
                  100 * sum / (double)nt);
        size_t n = 1;
        CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
        CHECK_EQ(n, 0);
        tt_mesh_free(&base);
        tt_mesh_free(&m);
        tt_tree_destroy(pt);
        tt_tree_destroy(fit);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    tt_context_destroy(ctx);
    return 0;
}
