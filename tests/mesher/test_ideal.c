/* The ideal surface (union of round cones) against brute force. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <stdlib.h>
#include <string.h>

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / (double)0x1000000;
}

/* A random tree: nseg segments of 2..5 sections, children hang off random
 * earlier segments, radii 0.5..2. */
static tt_tree *random_tree(tt_context *ctx, unsigned seed, int nseg)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    unsigned s = seed;
    for (int g = 0; g < nseg; g++) {
        tt_section sec[6];
        int n = 1 + (int)(urand(&s) * 4);
        int parent = g == 0 ? -1 : (int)(urand(&s) * g);
        double c[3] = {0, 0, 0};
        if (parent >= 0) {
            const tt_segment *pg = &tt_tree_segments(t)[parent];
            memcpy(c, tt_tree_sections(t)[pg->first + pg->count - 1].c, sizeof c);
        }
        int k = 0;
        if (parent < 0) {
            sec[k].c[0] = c[0]; sec[k].c[1] = c[1]; sec[k].c[2] = c[2];
            sec[k].r = 0.5 + 1.5 * urand(&s);
            k++;
        }
        for (int i = 0; i < n; i++, k++) {
            for (int a = 0; a < 3; a++)
                c[a] += (urand(&s) - 0.5) * 8;
            memcpy(sec[k].c, c, sizeof c);
            sec[k].r = 0.5 + 1.5 * urand(&s);
        }
        if (tt_tree_add_segment(ctx, t, parent, (size_t)k, sec, NULL)) {
            tt_tree_destroy(t);
            return NULL;
        }
    }
    return t;
}

/* min over balls along the slab of |p - c(t)| - r(t), t sampled finely and
 * refined by golden section around the best sample. */
static double brute_slab(const tt_section *A, const tt_section *B, const double p[3])
{
    double best = INFINITY, bt = 0;
    const int N = 400;
    for (int i = 0; i <= N; i++) {
        double t = (double)i / N, d2 = 0;
        for (int a = 0; a < 3; a++) {
            double x = A->c[a] + t * (B->c[a] - A->c[a]) - p[a];
            d2 += x * x;
        }
        double d = sqrt(d2) - (A->r + t * (B->r - A->r));
        if (d < best) { best = d; bt = t; }
    }
    double lo = bt - 1.0 / N, hi = bt + 1.0 / N;
    if (lo < 0) lo = 0;
    if (hi > 1) hi = 1;
    for (int it = 0; it < 60; it++) {
        double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618, f[2];
        double ts[2] = {m1, m2};
        for (int j = 0; j < 2; j++) {
            double d2 = 0;
            for (int a = 0; a < 3; a++) {
                double x = A->c[a] + ts[j] * (B->c[a] - A->c[a]) - p[a];
                d2 += x * x;
            }
            f[j] = sqrt(d2) - (A->r + ts[j] * (B->r - A->r));
        }
        if (f[0] < f[1]) hi = m2; else lo = m1;
        if (f[0] < best) best = f[0];
        if (f[1] < best) best = f[1];
    }
    return best;
}

static double brute(const tt_tree *t, const double p[3])
{
    const tt_segment *seg = tt_tree_segments(t);
    const tt_section *sec = tt_tree_sections(t);
    double best = INFINITY;
    for (size_t g = 0; g < tt_tree_segment_count(t); g++)
        for (uint32_t i = 0; i + 1 < seg[g].count; i++) {
            double d = brute_slab(&sec[seg[g].first + i], &sec[seg[g].first + i + 1], p);
            if (d < best) best = d;
        }
    return best;
}

TEST(ideal_matches_brute_force)
{
    tt_context *ctx = tt_context_create(NULL);
    int outside = 0, inside = 0;
    for (unsigned seed = 1; seed <= 6; seed++) {
        tt_tree *t = random_tree(ctx, seed, 25);
        CHECK(t);
        tt_ideal *id;
        CHECK_OK(ctx, tt_ideal_create(ctx, t, &id));
        unsigned s = seed * 77;
        for (int q = 0; q < 300; q++) {
            /* points around a random section, inside and outside */
            const tt_section *sc = &tt_tree_sections(t)[(size_t)(urand(&s) * tt_tree_section_count(t))];
            double p[3];
            for (int a = 0; a < 3; a++)
                p[a] = sc->c[a] + (urand(&s) - 0.5) * 6 * sc->r;
            tt_ideal_info info;
            double d = tt_ideal_distance(id, p, &info);
            double b = brute(t, p);
            if (b > 0) {
                /* outside the union: min over balls is the exact distance */
                CHECK_NEAR(d, b, 1e-6 * (1 + fabs(b)));
                outside++;
            } else {
                /* inside: same sign, and at least as deep as the deepest ball */
                CHECK_MSG(d <= 1e-9 && d <= b + 1e-6, "inside: ideal %g, balls %g", d, b);
                inside++;
            }
            /* the closest point is at |d| and on the surface of its cone */
            double e = sqrt((p[0] - info.closest[0]) * (p[0] - info.closest[0]) +
                            (p[1] - info.closest[1]) * (p[1] - info.closest[1]) +
                            (p[2] - info.closest[2]) * (p[2] - info.closest[2]));
            CHECK_NEAR(e, fabs(d), 1e-6 * (1 + fabs(d)));
            CHECK(info.segment >= 0 && info.radius >= 0.5 - 1e-9 && info.radius <= 2 + 1e-9);
            /* joint distance against brute force */
            const tt_segment *seg = tt_tree_segments(t);
            double jd = INFINITY;
            for (size_t g = 0; g < tt_tree_segment_count(t); g++) {
                int nc = 0;
                for (int32_t c = seg[g].first_child; c >= 0; c = seg[c].next_sibling)
                    nc++;
                if (nc < 2)
                    continue;
                const double *jc = tt_tree_sections(t)[seg[g].first + seg[g].count - 1].c;
                double dd = sqrt((p[0] - jc[0]) * (p[0] - jc[0]) + (p[1] - jc[1]) * (p[1] - jc[1]) +
                                 (p[2] - jc[2]) * (p[2] - jc[2]));
                if (dd < jd) jd = dd;
            }
            CHECK_NEAR(info.joint_distance, jd, 1e-9 * (1 + jd));
        }
        tt_ideal_destroy(id);
        tt_tree_destroy(t);
    }
    CHECK(outside > 300 && inside > 100);
    tt_context_destroy(ctx);
    return 0;
}

TEST(ideal_known_values)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    /* a cylinder r=1 from x=0 to x=10, then a cone r 1 -> 3 to x=20 */
    tt_section s[3] = {{{0, 0, 0}, 1}, {{10, 0, 0}, 1}, {{20, 0, 0}, 3}};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 3, s, NULL));
    tt_ideal *id;
    CHECK_OK(ctx, tt_ideal_create(ctx, t, &id));
    double p1[3] = {5, 4, 0}, p2[3] = {5, 0.25, 0}, p3[3] = {-3, 0, 4}, p4[3] = {25, 0, 0};
    tt_ideal_info info;
    CHECK_NEAR(tt_ideal_distance(id, p1, &info), 3, 1e-12);
    CHECK_NEAR(info.closest[1], 1, 1e-12);
    CHECK_NEAR(info.radius, 1, 1e-12);
    CHECK_EQ(info.slab, 0);
    CHECK(isinf(info.joint_distance));
    CHECK_NEAR(tt_ideal_distance(id, p2, NULL), -0.75, 1e-12);
    CHECK_NEAR(tt_ideal_distance(id, p3, NULL), 4, 1e-12);
    CHECK_NEAR(tt_ideal_distance(id, p4, &info), 2, 1e-12);
    CHECK_EQ(info.slab, 1);
    CHECK_NEAR(info.radius, 3, 1e-12);
    tt_ideal_destroy(id);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
