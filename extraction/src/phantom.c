/* A CTA-like phantom with a known vessel tree: a liver-like portal tree
 * (tt_phantom_tree) and its voxelization with partial volume, scanner blur,
 * noise and a bright bone-like distractor (tt_phantom_volume).  Pure C,
 * deterministic in the seed, no threads. */
#include "tubetree/extraction.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* phantom_kinds.c */
void tt_phantom_kind_voxels_(const tt_phantom_options *o, const tt_tree *tree, tt_volume *v);
void tt_phantom_kind_gaps_(const tt_phantom_options *o, const tt_tree *tree, tt_volume *v);
tt_status tt_phantom_kind_finish_(tt_context *ctx, const tt_phantom_options *o, tt_volume *v);

#define PI 3.14159265358979323846

void tt_phantom_options_default(tt_phantom_options *o)
{
    memset(o, 0, sizeof *o);
    o->seed = 1;
    o->dim[0] = 160;
    o->dim[1] = 160;
    o->dim[2] = 128;
    o->spacing[0] = o->spacing[1] = o->spacing[2] = 0.8;
    o->direction[0] = o->direction[4] = o->direction[8] = 1.0;
    o->noise_sigma = 20.0;
    o->vessel_hu = 350.0;
    o->tissue_hu = 60.0;
    o->blur_mm = 0.5;
    o->bone = 1;
    o->bone_hu = 1000.0;
    o->r_max = 8.0;
    o->r_min = 0.5;
    o->max_segments = 80;
    o->kind = TT_PHANTOM_CTA;
    o->bias = 0.3;
}

void tt_phantom_oblique_direction(double rx_deg, double ry_deg, double rz_deg,
                                  double direction[9])
{
    double a = rx_deg * PI / 180, b = ry_deg * PI / 180, c = rz_deg * PI / 180;
    double rx[9] = {1, 0, 0, 0, cos(a), -sin(a), 0, sin(a), cos(a)};
    double ry[9] = {cos(b), 0, sin(b), 0, 1, 0, -sin(b), 0, cos(b)};
    double rz[9] = {cos(c), -sin(c), 0, sin(c), cos(c), 0, 0, 0, 1};
    double t[9];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            t[3 * r + k] = ry[3 * r] * rx[k] + ry[3 * r + 1] * rx[3 + k] + ry[3 * r + 2] * rx[6 + k];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            direction[3 * r + k] =
                rz[3 * r] * t[k] + rz[3 * r + 1] * t[3 + k] + rz[3 * r + 2] * t[6 + k];
}

/* ---- deterministic random numbers (splitmix64) --------------------------- */
typedef struct rng {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *g)
{
    uint64_t z = (g->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double rng_uniform(rng *g) { return (double)(rng_next(g) >> 11) * (1.0 / 9007199254740992.0); }
static double rng_range(rng *g, double lo, double hi) { return lo + (hi - lo) * rng_uniform(g); }

/* ---- small vector helpers ------------------------------------------------ */
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }
static void normalize3(double a[3])
{
    double n = norm3(a);
    if (n > 0) {
        a[0] /= n;
        a[1] /= n;
        a[2] /= n;
    }
}
static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
/* Two unit vectors perpendicular to unit d. */
static void perp_basis(const double d[3], double u[3], double v[3])
{
    double t[3] = {1, 0, 0};
    if (fabs(d[0]) > 0.8) {
        t[0] = 0;
        t[1] = 1;
    }
    cross3(d, t, u);
    normalize3(u);
    cross3(d, u, v);
}
/* Unit direction at angle `angle` from d, rotated by `phi` about d. */
static void deviate(const double d[3], double angle, double phi, double out[3])
{
    double u[3], v[3];
    perp_basis(d, u, v);
    for (int a = 0; a < 3; ++a)
        out[a] = cos(angle) * d[a] + sin(angle) * (cos(phi) * u[a] + sin(phi) * v[a]);
    normalize3(out);
}

/* ---- geometry of the phantom ---------------------------------------------- */
/* Radius (mm) of the ball around LPS (0,0,0) that fits in the volume in any
 * orientation: half the shortest physical extent. */
static double ball_radius(const tt_phantom_options *o)
{
    double r = DBL_MAX;
    for (int a = 0; a < 3; ++a) {
        double e = 0.5 * (double)(o->dim[a] > 0 ? o->dim[a] - 1 : 0) * o->spacing[a];
        if (e < r)
            r = e;
    }
    return r;
}

int tt_phantom_bone_box(const tt_phantom_options *o, double center[3], double half[3])
{
    if (!o->bone)
        return 0;
    double R = ball_radius(o);
    /* posterior (+P), like a vertebral body or a rib cluster */
    center[0] = 0.0;
    center[1] = 0.62 * R;
    center[2] = 0.0;
    half[0] = 0.30 * R;
    half[1] = 0.12 * R;
    half[2] = 0.50 * R;
    return 1;
}

/* ---- the tree -------------------------------------------------------------- */
typedef struct pending {
    int32_t parent;
    double start[3], dir[3];
    double r;
    int gen;
} pending;

typedef struct grower {
    tt_context *ctx;
    const tt_phantom_options *o;
    rng g;
    double R;          /* ball radius */
    int has_bone;
    double bc[3], bh[3];
    tt_section *placed; /* all section centres so far (collision scoring) */
    size_t nplaced, capplaced;
} grower;

/* How far p is inside the allowed region (ball minus bone), minus r; and
 * the outward normal of the nearest violated boundary. */
static double room(const grower *w, const double p[3], double r, double out_n[3])
{
    double lim = 0.92 * w->R - r - 1.0;
    double d = norm3(p);
    double best = lim - d;
    if (out_n) {
        for (int a = 0; a < 3; ++a)
            out_n[a] = d > 0 ? p[a] / d : 0;
    }
    if (w->has_bone) {
        /* keep a clear margin in front of the bone box (its -P face) */
        double face = w->bc[1] - w->bh[1] - r - 0.12 * w->R;
        double m = face - p[1];
        if (m < best) {
            best = m;
            if (out_n) {
                out_n[0] = 0;
                out_n[1] = 1;
                out_n[2] = 0;
            }
        }
    }
    return best;
}

/* Clearance of a candidate end point against the sections placed so far. */
static double clearance(const grower *w, const double p[3], double r, size_t skip_from)
{
    double best = DBL_MAX;
    for (size_t i = 0; i < skip_from; ++i) {
        double d[3] = {p[0] - w->placed[i].c[0], p[1] - w->placed[i].c[1], p[2] - w->placed[i].c[2]};
        double c = norm3(d) - r - w->placed[i].r;
        if (c < best)
            best = c;
    }
    double rm = room(w, p, r, NULL);
    return rm < best ? rm : best;
}

static tt_status place(grower *w, const tt_section *s)
{
    if (w->nplaced == w->capplaced) {
        size_t cap = w->capplaced ? 2 * w->capplaced : 256;
        tt_section *n = tt_realloc(w->ctx, w->placed, cap * sizeof *n);
        if (!n)
            return tt_error(w->ctx, TT_ERR_NOMEM, "phantom: out of memory");
        w->placed = n;
        w->capplaced = cap;
    }
    w->placed[w->nplaced++] = *s;
    return TT_OK;
}

/* Length of a segment of radius r at generation gen. */
static double seg_length(grower *w, double r, int gen)
{
    double L = w->R * 0.42 * pow(0.78, gen) * rng_range(&w->g, 0.8, 1.2);
    if (L < 6.0 * r)
        L = 6.0 * r;
    if (L < 4.0)
        L = 4.0;
    return L;
}

/* Grow the sections of one segment from p.start along p.dir (the joint
 * itself is not included); returns the count in *n (<= cap). */
static size_t grow_sections(grower *w, const pending *p, double r_end, double L,
                            tt_section *out, size_t cap, double end_dir[3])
{
    double step = p->r > 1.5 ? p->r : 1.5;
    if (step > 3.0)
        step = 3.0;
    size_t n = (size_t)ceil(L / step);
    if (n < 2)
        n = 2;
    if (n > cap)
        n = cap;
    step = L / (double)n;
    double pos[3] = {p->start[0], p->start[1], p->start[2]};
    double dir[3] = {p->dir[0], p->dir[1], p->dir[2]};
    double bend_phi = rng_range(&w->g, 0, 2 * PI);
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
        double r = p->r + (r_end - p->r) * (double)(i + 1) / (double)n;
        /* gentle curvature: a slowly turning bend */
        bend_phi += rng_range(&w->g, -0.4, 0.4);
        deviate(dir, rng_range(&w->g, 0.0, 0.06), bend_phi, dir);
        double nxt[3] = {pos[0] + step * dir[0], pos[1] + step * dir[1], pos[2] + step * dir[2]};
        double nout[3];
        double rm = room(w, nxt, r, nout);
        if (rm < 4.0) {
            /* steer away from the boundary: remove the outward component */
            double c = dot3(dir, nout);
            if (c > -0.3)
                for (int a = 0; a < 3; ++a)
                    dir[a] -= (c + 0.3) * nout[a];
            normalize3(dir);
            for (int a = 0; a < 3; ++a)
                nxt[a] = pos[a] + step * dir[a];
            if (room(w, nxt, r, NULL) < 0.0)
                break; /* no room: end the segment here */
        }
        memcpy(pos, nxt, sizeof pos);
        out[k].c[0] = pos[0];
        out[k].c[1] = pos[1];
        out[k].c[2] = pos[2];
        out[k].r = r;
        ++k;
    }
    memcpy(end_dir, dir, 3 * sizeof(double));
    return k;
}

/* Choose a child direction at `angle` from d, the best of a few rotations
 * about d by clearance of the tentative end point. */
static void choose_dir(grower *w, const double start[3], const double d[3], double angle,
                       double r, double L, double avoid_phi, double out[3], double *phi_out)
{
    double best = -DBL_MAX;
    for (int t = 0; t < 8; ++t) {
        double phi = avoid_phi + PI * (0.5 + rng_uniform(&w->g)); /* opposite half */
        double c[3];
        deviate(d, angle, phi, c);
        double e[3] = {start[0] + L * c[0], start[1] + L * c[1], start[2] + L * c[2]};
        double m[3] = {start[0] + 0.5 * L * c[0], start[1] + 0.5 * L * c[1], start[2] + 0.5 * L * c[2]};
        double s = clearance(w, e, r, w->nplaced);
        double sm = clearance(w, m, r, w->nplaced > 4 ? w->nplaced - 4 : 0);
        if (sm < s)
            s = sm;
        if (s > best) {
            best = s;
            memcpy(out, c, 3 * sizeof(double));
            *phi_out = phi;
        }
    }
}

tt_status tt_phantom_tree(tt_context *ctx, const tt_phantom_options *o, tt_tree **out)
{
    if (!o || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_phantom_tree: NULL argument");
    *out = NULL;
    if (!(o->r_max > 0) || !(o->r_min > 0) || o->r_min > o->r_max)
        return tt_error(ctx, TT_ERR_INVALID, "phantom: radii must satisfy 0 < r_min <= r_max");
    grower w;
    memset(&w, 0, sizeof w);
    w.ctx = ctx;
    w.o = o;
    w.g.s = o->seed ^ 0x7475626574726565ull; /* "tubetree" */
    w.R = ball_radius(o);
    if (w.R < 4.0 * o->r_max)
        return tt_error(ctx, TT_ERR_INVALID,
                        "phantom: the volume (%.1f mm inscribed radius) is too small for a tree of "
                        "root radius %.1f mm",
                        w.R, o->r_max);
    w.has_bone = tt_phantom_bone_box(o, w.bc, w.bh);
    size_t max_seg = o->max_segments < 4 ? 4 : o->max_segments;

    tt_tree *tree = NULL;
    tt_status st = tt_tree_create(ctx, &tree);
    if (st)
        return st;
    enum { MAXSEC = 256 };
    tt_section sec[MAXSEC + 1];
    pending *queue = tt_calloc(ctx, max_seg + 4, sizeof *queue);
    if (!queue) {
        tt_tree_destroy(tree);
        return tt_error(ctx, TT_ERR_NOMEM, "phantom: out of memory");
    }
    size_t qhead = 0, qtail = 0, added = 0;

    /* root: the portal trunk enters from the patient's right (-L) */
    {
        double R = w.R;
        double start[3] = {-(0.88 * R - o->r_max - 2.0), -0.1 * R, rng_range(&w.g, -0.05, 0.05) * R};
        double dir[3] = {1, 0.1, 0.05};
        normalize3(dir);
        pending p = {-1, {start[0], start[1], start[2]}, {dir[0], dir[1], dir[2]}, o->r_max, 0};
        sec[0].c[0] = start[0];
        sec[0].c[1] = start[1];
        sec[0].c[2] = start[2];
        sec[0].r = o->r_max;
        double end_dir[3];
        size_t n = grow_sections(&w, &p, o->r_max * 0.95, 0.32 * R, sec + 1, MAXSEC, end_dir);
        int32_t idx;
        if ((st = tt_tree_add_segment(ctx, tree, -1, n + 1, sec, &idx)) != TT_OK)
            goto fail;
        for (size_t i = 0; i <= n; ++i)
            if ((st = place(&w, &sec[i])) != TT_OK)
                goto fail;
        ++added;
        /* the trifurcation: three lobar branches (Murray: sum r^3 ~ r^3) */
        const tt_section *end = &sec[n];
        double rr[3] = {0.72, 0.62, 0.55};
        double ang[3] = {0.35, 0.85, 0.9};
        double phi0 = rng_range(&w.g, 0, 2 * PI);
        for (int c = 0; c < 3; ++c) {
            pending q;
            q.parent = idx;
            memcpy(q.start, end->c, sizeof q.start);
            deviate(end_dir, ang[c], phi0 + c * 2.0 * PI / 3.0, q.dir);
            q.r = end->r * rr[c];
            q.gen = 1;
            queue[qtail++] = q;
        }
    }

    while (qhead < qtail) {
        pending p = queue[qhead++];
        double L = seg_length(&w, p.r, p.gen);
        double r_end = p.r * 0.92;
        if (r_end < o->r_min)
            r_end = o->r_min;
        if (p.r < o->r_min)
            p.r = o->r_min;
        double end_dir[3];
        size_t n = grow_sections(&w, &p, r_end, L, sec, MAXSEC, end_dir);
        if (n == 0) {
            /* no room at all: a short stub keeps the planned branch */
            memcpy(sec[0].c, p.start, sizeof sec[0].c);
            for (int a = 0; a < 3; ++a)
                sec[0].c[a] += 0.5 * p.r * p.dir[a] + 0.5;
            sec[0].r = p.r;
            n = 1;
        }
        int32_t idx;
        if ((st = tt_tree_add_segment(ctx, tree, p.parent, n, sec, &idx)) != TT_OK)
            goto fail;
        for (size_t i = 0; i < n; ++i)
            if ((st = place(&w, &sec[i])) != TT_OK)
                goto fail;
        ++added;
        const tt_section *end = &sec[n - 1];
        int full_length = n >= 2;
        if (!full_length || end->r < 2.0 * o->r_min || added + (qtail - qhead) + 2 > max_seg)
            continue; /* a leaf */
        /* bifurcation: a major continuation and a minor side branch */
        double rmaj = end->r * rng_range(&w.g, 0.80, 0.90);
        double rmin = end->r * rng_range(&w.g, 0.42, 0.62);
        if (rmin < o->r_min)
            rmin = o->r_min;
        double Lguess = seg_length(&w, rmaj, p.gen + 1);
        pending a, b;
        double phi;
        a.parent = b.parent = idx;
        memcpy(a.start, end->c, sizeof a.start);
        memcpy(b.start, end->c, sizeof b.start);
        choose_dir(&w, end->c, end_dir, rng_range(&w.g, 0.2, 0.45), rmaj, Lguess,
                   rng_range(&w.g, 0, 2 * PI), a.dir, &phi);
        choose_dir(&w, end->c, end_dir, rng_range(&w.g, 0.8, 1.2), rmin, 0.7 * Lguess, phi,
                   b.dir, &phi);
        a.r = rmaj;
        b.r = rmin;
        a.gen = b.gen = p.gen + 1;
        queue[qtail++] = a;
        queue[qtail++] = b;
    }
    tt_free(ctx, queue);
    tt_free(ctx, w.placed);
    *out = tree;
    return TT_OK;
fail:
    tt_free(ctx, queue);
    tt_free(ctx, w.placed);
    tt_tree_destroy(tree);
    return st;
}

/* ---- voxelization ---------------------------------------------------------- */

/* Signed distance from p to the round cone (spheres a,ra and b,rb swept
 * linearly), and the outward unit normal there (Quilez's exact formula). */
static double round_cone(const double p[3], const double a[3], double ra, const double b[3],
                         double rb, double nrm[3])
{
    double ba[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double pa[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double l2 = dot3(ba, ba);
    double rr = ra - rb;
    double a2 = l2 - rr * rr;
    if (a2 <= 1e-12) {
        /* one sphere holds the other */
        const double *c = ra >= rb ? a : b;
        double r = ra >= rb ? ra : rb;
        double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        double n = norm3(d);
        for (int k = 0; k < 3; ++k)
            nrm[k] = n > 0 ? d[k] / n : 0;
        return n - r;
    }
    double il2 = 1.0 / l2;
    double y = dot3(pa, ba);
    double z = y - l2;
    double xv[3] = {pa[0] * l2 - ba[0] * y, pa[1] * l2 - ba[1] * y, pa[2] * l2 - ba[2] * y};
    double x2 = dot3(xv, xv);
    double y2 = y * y * l2;
    double z2 = z * z * l2;
    double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
    if ((z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0) * a2 * z2 > k) {
        double d[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
        double n = norm3(d);
        for (int q = 0; q < 3; ++q)
            nrm[q] = n > 0 ? d[q] / n : 0;
        return sqrt(x2 + z2) * il2 - rb;
    }
    if ((y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0) * a2 * y2 < k) {
        double n = norm3(pa);
        for (int q = 0; q < 3; ++q)
            nrm[q] = n > 0 ? pa[q] / n : 0;
        return sqrt(x2 + y2) * il2 - ra;
    }
    /* the side: radial direction tilted by the cone's half angle */
    double xn = sqrt(x2);
    double L = sqrt(l2);
    double s = rr / L, c = sqrt(a2) / L;
    for (int q = 0; q < 3; ++q)
        nrm[q] = (xn > 0 ? c * xv[q] / xn : 0) + s * ba[q] / L;
    return (sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
}

/* Physical width of a voxel along unit n (projection of the voxel box). */
static double voxel_width(const tt_volume *v, const double n[3])
{
    double w = 0;
    for (int c = 0; c < 3; ++c) {
        double col = n[0] * v->direction[c] + n[1] * v->direction[3 + c] + n[2] * v->direction[6 + c];
        w += fabs(col) * v->spacing[c];
    }
    return w;
}

/* Index box (inclusive, clipped) of the LPS box [lo, hi]; 0 when empty. */
static int index_box(const tt_volume *v, const double lo[3], const double hi[3], size_t b0[3],
                     size_t b1[3])
{
    double mn[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, mx[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (int c = 0; c < 8; ++c) {
        double p[3] = {(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]};
        double ijk[3];
        tt_volume_lps_to_index(v, p, ijk);
        for (int a = 0; a < 3; ++a) {
            if (ijk[a] < mn[a])
                mn[a] = ijk[a];
            if (ijk[a] > mx[a])
                mx[a] = ijk[a];
        }
    }
    for (int a = 0; a < 3; ++a) {
        double top = (double)(v->dim[a] - 1);
        if (mx[a] < 0 || mn[a] > top)
            return 0;
        b0[a] = mn[a] <= 0 ? 0 : (size_t)floor(mn[a]);
        b1[a] = mx[a] >= top ? v->dim[a] - 1 : (size_t)ceil(mx[a]);
    }
    return 1;
}

static void grow_box(size_t r0[3], size_t r1[3], const size_t b0[3], const size_t b1[3], int *any)
{
    for (int a = 0; a < 3; ++a) {
        if (!*any || b0[a] < r0[a])
            r0[a] = b0[a];
        if (!*any || b1[a] > r1[a])
            r1[a] = b1[a];
    }
    *any = 1;
}

/* Rounded box SDF (axis-aligned in LPS). */
static double rounded_box(const double p[3], const double c[3], const double h[3], double rr,
                          double nrm[3])
{
    double q[3], m[3], out = 0, in = -DBL_MAX;
    int arg = 0;
    for (int a = 0; a < 3; ++a) {
        double d = p[a] - c[a];
        q[a] = fabs(d) - (h[a] - rr);
        m[a] = q[a] > 0 ? q[a] * (d < 0 ? -1 : 1) : 0;
        out += m[a] * m[a];
        if (q[a] > in) {
            in = q[a];
            arg = a;
        }
    }
    out = sqrt(out);
    if (out > 0) {
        for (int a = 0; a < 3; ++a)
            nrm[a] = m[a] / out;
    } else {
        nrm[0] = nrm[1] = nrm[2] = 0;
        nrm[arg] = p[arg] < c[arg] ? -1 : 1;
    }
    return out + (in < 0 ? in : 0) - rr;
}

/* Separable Gaussian (sigma in voxels per axis) inside the box r0..r1, in place. */
static tt_status blur_box(tt_context *ctx, tt_volume *v, const double sigma[3], const size_t r0[3],
                          const size_t r1[3])
{
    size_t maxlen = 0;
    for (int a = 0; a < 3; ++a)
        if (r1[a] - r0[a] + 1 > maxlen)
            maxlen = r1[a] - r0[a] + 1;
    float *line = tt_alloc(ctx, 2 * maxlen * sizeof(float));
    if (!line)
        return tt_error(ctx, TT_ERR_NOMEM, "phantom: out of memory");
    float *res = line + maxlen;
    size_t stride[3] = {1, v->dim[0], v->dim[0] * v->dim[1]};
    for (int a = 0; a < 3; ++a) {
        if (!(sigma[a] >= 0.25))
            continue;
        int rad = (int)ceil(3.0 * sigma[a]);
        double kern[64];
        if (rad > 63)
            rad = 63;
        double ksum = 0;
        for (int t = 0; t <= rad; ++t) {
            kern[t] = exp(-0.5 * (double)(t * t) / (sigma[a] * sigma[a]));
            ksum += t ? 2 * kern[t] : kern[t];
        }
        for (int t = 0; t <= rad; ++t)
            kern[t] /= ksum;
        int b = (a + 1) % 3, c = (a + 2) % 3;
        size_t len = r1[a] - r0[a] + 1;
        for (size_t jc = r0[c]; jc <= r1[c]; ++jc)
            for (size_t jb = r0[b]; jb <= r1[b]; ++jb) {
                float *p = v->data + jb * stride[b] + jc * stride[c] + r0[a] * stride[a];
                int flat = 1;
                for (size_t i = 0; i < len; ++i) {
                    line[i] = p[i * stride[a]];
                    flat &= line[i] == line[0];
                }
                if (flat)
                    continue; /* nothing to blur on this line */
                for (size_t i = 0; i < len; ++i) {
                    double s = kern[0] * line[i];
                    for (int t = 1; t <= rad; ++t) {
                        size_t lo = i >= (size_t)t ? i - (size_t)t : 0;
                        size_t hi = i + (size_t)t < len ? i + (size_t)t : len - 1;
                        s += kern[t] * ((double)line[lo] + (double)line[hi]);
                    }
                    res[i] = (float)s;
                }
                for (size_t i = 0; i < len; ++i)
                    p[i * stride[a]] = res[i];
            }
    }
    tt_free(ctx, line);
    return TT_OK;
}

/* Standard normal quantiles at (i + 0.5) / n, by Newton on erfc. */
static void normal_table(float *t, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        double p = ((double)i + 0.5) / (double)n;
        double x = 0;
        for (int it = 0; it < 60; ++it) {
            double f = 0.5 * erfc(-x / sqrt(2.0)) - p;
            double d = exp(-0.5 * x * x) / sqrt(2 * PI);
            double step = f / d;
            if (step > 1)
                step = 1;
            if (step < -1)
                step = -1;
            x -= step;
            if (fabs(step) < 1e-12)
                break;
        }
        t[i] = (float)x;
    }
}

tt_status tt_phantom_volume(tt_context *ctx, const tt_phantom_options *o, const tt_tree *tree,
                            tt_volume *out)
{
    if (!o || !tree || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_phantom_volume: NULL argument");
    tt_volume v;
    tt_volume_init(&v);
    /* centred on LPS (0,0,0) */
    double half[3], origin[3];
    for (int a = 0; a < 3; ++a)
        half[a] = 0.5 * (double)(o->dim[a] ? o->dim[a] - 1 : 0) * o->spacing[a];
    for (int r = 0; r < 3; ++r)
        origin[r] = -(o->direction[3 * r] * half[0] + o->direction[3 * r + 1] * half[1] +
                      o->direction[3 * r + 2] * half[2]);
    tt_status st = tt_volume_alloc(ctx, &v, o->dim, origin, o->spacing, o->direction);
    if (st)
        return st;
    size_t nvox = tt_volume_voxel_count(&v);
    /* pass 1: the smallest normalised signed distance t = d / width */
    for (size_t i = 0; i < nvox; ++i)
        v.data[i] = 1.0f;
    size_t r0[3] = {0, 0, 0}, r1[3] = {0, 0, 0};
    int any = 0;
    const tt_segment *segs = tt_tree_segments(tree);
    const tt_section *secs = tt_tree_sections(tree);
    double wmax = v.spacing[0] + v.spacing[1] + v.spacing[2];
    for (size_t s = 0; s < tt_tree_segment_count(tree); ++s) {
        for (uint32_t k = 0; k + 1 < segs[s].count; ++k) {
            const tt_section *A = &secs[segs[s].first + k], *B = &secs[segs[s].first + k + 1];
            double lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
                lo[a] = fmin(A->c[a] - A->r, B->c[a] - B->r) - wmax;
                hi[a] = fmax(A->c[a] + A->r, B->c[a] + B->r) + wmax;
            }
            size_t b0[3], b1[3];
            if (!index_box(&v, lo, hi, b0, b1))
                continue;
            grow_box(r0, r1, b0, b1, &any);
            for (size_t z = b0[2]; z <= b1[2]; ++z)
                for (size_t y = b0[1]; y <= b1[1]; ++y)
                    for (size_t x = b0[0]; x <= b1[0]; ++x) {
                        double ijk[3] = {(double)x, (double)y, (double)z}, p[3], n[3];
                        tt_volume_index_to_lps(&v, ijk, p);
                        double d = round_cone(p, A->c, A->r, B->c, B->r, n);
                        if (d > wmax)
                            continue;
                        float t = (float)(d / voxel_width(&v, n));
                        float *q = &TT_VOXEL(&v, x, y, z);
                        if (t < *q)
                            *q = t;
                    }
        }
    }
    /* pass 2: partial-volume fraction -> HU (t = 1 where nothing was near) */
    float tissue = (float)o->tissue_hu, contrast = (float)(o->vessel_hu - o->tissue_hu);
    for (size_t i = 0; i < nvox; ++i) {
        float f = 0.5f - v.data[i];
        f = f < 0 ? 0 : f > 1 ? 1 : f;
        v.data[i] = tissue + contrast * f;
    }
    double bc[3], bh[3];
    if (tt_phantom_bone_box(o, bc, bh)) {
        double rr = 0.3 * fmin(bh[0], fmin(bh[1], bh[2]));
        double lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = bc[a] - bh[a] - wmax;
            hi[a] = bc[a] + bh[a] + wmax;
        }
        size_t b0[3], b1[3];
        if (index_box(&v, lo, hi, b0, b1)) {
            float bone = (float)(o->bone_hu - o->tissue_hu);
            for (size_t z = b0[2]; z <= b1[2]; ++z)
                for (size_t y = b0[1]; y <= b1[1]; ++y)
                    for (size_t x = b0[0]; x <= b1[0]; ++x) {
                        double ijk[3] = {(double)x, (double)y, (double)z}, p[3], n[3];
                        tt_volume_index_to_lps(&v, ijk, p);
                        double d = rounded_box(p, bc, bh, rr, n);
                        double f = 0.5 - d / voxel_width(&v, n);
                        if (f <= 0)
                            continue;
                        TT_VOXEL(&v, x, y, z) += bone * (float)(f > 1 ? 1 : f);
                    }
            grow_box(r0, r1, b0, b1, &any);
        }
    }
    /* the split kind's occlusions (phantom_kinds.c) */
    tt_phantom_kind_gaps_(o, tree, &v);
    /* pass 3: the scanner's blur, only where something is not flat tissue */
    if (any && o->blur_mm > 0) {
        double sigma[3];
        for (int a = 0; a < 3; ++a) {
            sigma[a] = o->blur_mm / v.spacing[a];
            size_t m = (size_t)ceil(3.0 * sigma[a]) + 1;
            r0[a] = r0[a] > m ? r0[a] - m : 0;
            r1[a] = r1[a] + m < v.dim[a] ? r1[a] + m : v.dim[a] - 1;
        }
        if ((st = blur_box(ctx, &v, sigma, r0, r1)) != TT_OK) {
            tt_volume_free(&v);
            return st;
        }
    }
    /* MR: the bias field and bright fat (phantom_kinds.c) */
    tt_phantom_kind_voxels_(o, tree, &v);
    /* pass 4: noise (table of normal quantiles, four per random word) */
    if (o->noise_sigma > 0) {
        enum { NT = 65536 };
        float *tab = tt_alloc(ctx, NT * sizeof(float));
        if (!tab) {
            tt_volume_free(&v);
            return tt_error(ctx, TT_ERR_NOMEM, "phantom: out of memory");
        }
        normal_table(tab, NT);
        float sg = (float)o->noise_sigma;
        for (size_t i = 0; i < NT; ++i)
            tab[i] *= sg;
        rng g = {o->seed * 0x2545F4914F6CDD1Dull + 0x6e6f697365ull};
        size_t i = 0;
        for (; i + 4 <= nvox; i += 4) {
            uint64_t u = rng_next(&g);
            v.data[i] += tab[u & 0xFFFF];
            v.data[i + 1] += tab[(u >> 16) & 0xFFFF];
            v.data[i + 2] += tab[(u >> 32) & 0xFFFF];
            v.data[i + 3] += tab[u >> 48];
        }
        uint64_t u = rng_next(&g);
        for (; i < nvox; ++i, u >>= 16)
            v.data[i] += tab[u & 0xFFFF];
        tt_free(ctx, tab);
    }
    st = tt_phantom_kind_finish_(ctx, o, &v);
    if (st) {
        tt_volume_free(&v);
        return st;
    }
    tt_volume_free(out);
    *out = v;
    return TT_OK;
}
