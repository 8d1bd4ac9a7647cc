/* Test fixture: the synthetic joints of bench_fidelity, bench_fit_joints and
 * the fit's joint test (a parent along +z from 0 to 30 mm sampled every
 * 0.5 mm, children of 60 sections leaving its end). */
#ifndef TT_JOINT_FIXTURE_H
#define TT_JOINT_FIXTURE_H

#include "tubetree/mesher.h"

#include <math.h>
#include <stdint.h>

#define JOINT_PI 3.14159265358979323846

/* parent along +z from 0 to 30; nk children at angle a around it, evenly
 * spread in azimuth.  seed != 0: each child's angle jittered by +- 5 deg,
 * its azimuth by +- 10 deg and its radius by +- 10 %, seeded per case. */
static inline tt_tree *jittered_star(tt_context *ctx, double a_deg, int nk, double rp, double rc,
                                     uint64_t seed)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    tt_section s[80];
    for (int i = 0; i <= 60; i++)
        s[i] = (tt_section){{0, 0, 0.5 * i}, rp};
    int32_t root;
    if (tt_tree_add_segment(ctx, t, -1, 61, s, &root))
        goto fail;
    uint64_t x = seed * 2654435761u + 1;
    for (int k = 0; k < nk; k++) {
        double j[3] = {0, 0, 0};
        for (int m = 0; m < 3 && seed; m++) { /* three uniform numbers in [-1, 1) */
            x = x * 6364136223846793005u + 1442695040888963407u;
            j[m] = 2.0 * (double)(x >> 11) / 9007199254740992.0 - 1.0;
        }
        double a = (a_deg + 5 * j[0]) * JOINT_PI / 180,
               phi = 2 * JOINT_PI * k / nk + 10 * j[1] * JOINT_PI / 180, r = rc * (1 + 0.1 * j[2]);
        double d[3] = {sin(a) * cos(phi), sin(a) * sin(phi), cos(a)};
        for (int i = 1; i <= 60; i++)
            s[i - 1] = (tt_section){{d[0] * 0.5 * i, d[1] * 0.5 * i, 30 + d[2] * 0.5 * i}, r};
        if (tt_tree_add_segment(ctx, t, root, 60, s, NULL))
            goto fail;
    }
    return t;
fail:
    tt_tree_destroy(t);
    return NULL;
}

static inline tt_tree *star(tt_context *ctx, double a_deg, int nk, double rp, double rc)
{
    return jittered_star(ctx, a_deg, nk, rp, rc, 0);
}

/* the straight continuation (radius rp) plus nside branches at angle a */
static inline tt_tree *main_and_side(tt_context *ctx, double a_deg, int nside, double rp, double rc)
{
    tt_tree *t = star(ctx, 0, 1, rp, rp);
    if (!t)
        return NULL;
    tt_section s[80];
    double a = a_deg * JOINT_PI / 180;
    for (int k = 0; k < nside; k++) {
        double phi = 2 * JOINT_PI * k / nside, d[3] = {sin(a) * cos(phi), sin(a) * sin(phi), cos(a)};
        for (int i = 1; i <= 60; i++)
            s[i - 1] = (tt_section){{d[0] * 0.5 * i, d[1] * 0.5 * i, 30 + d[2] * 0.5 * i}, rc};
        if (tt_tree_add_segment(ctx, t, 0, 60, s, NULL)) {
            tt_tree_destroy(t);
            return NULL;
        }
    }
    return t;
}

#endif
