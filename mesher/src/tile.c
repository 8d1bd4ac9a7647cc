/* The tiler (paper §2.3): TileTree, TileTrivially and TileJoint, exactly as
 * docs/tiling.md specifies them from the paper, without C recursion
 * (a chain of 10^6 joints is fine): TileTree runs over the segments in
 * index order (parents first), TileJoint on an explicit work stack.
 *
 * Squares.  Every realised cross-section gets a square V_k = c + s r (cos(k
 * pi/2) u + sin(k pi/2) w), w = n x u, s = ring_scale (room for the radius
 * correction of a subdivision stage).  Quadrant k lies between V_k and V_k+1.
 * The quad of a slab A -> B in quadrant k is (A_k, A_k+1, B_k+1, B_k): outward.
 *
 * Vertices.  V = 4S + 4 per component: the root's section 0 and every
 * section >= 1 get a square; a child's section 0 (the joint) never does — the
 * straightest child starts from the joint square J (the parent's last square,
 * normal n_avg), every other child from the four corners of the quad it is
 * attached to (the "hole").
 *
 * Faces.  Every slab has four quadrant slots.  A child C that is not the
 * straightest takes over one slot of the slab it is attached to: C's own quad
 * in quadrant modify(k) (the transition patch) is written into that slot,
 * and the quad that stood there is gone (it is the hole C grows out of).  So
 * Q = 4S - B + Z (+ caps), B the non-straightest children, Z the joints
 * without a forward child; since B = children - (joints - Z) this is
 * 4S - children + joints, which tt_tile_bound computes without geometry.
 * TileJoint quadrant visits = 4 J_f + 4 J_b + 3 B (J_f / J_b: joints with a
 * forward / backward child): one top-level call per group (4 quadrants, a
 * chain included) and one nested call per branch (3 quadrants); with no
 * backward child this is Table 1's 4 J + 3 B.
 *
 * How the open points of the paper are resolved (docs/tiling.md in full):
 *  - All-backward joints (no forward child, e.g. a tube that turns back or a
 *    joint whose children all leave backwards): every child is attached to
 *    the incoming segment's last slab (step 2a) and the joint square J,
 *    which nothing continues, is closed by one quad (J0,J1,J2,J3), outward
 *    along n_avg.  Counted in stats.all_backward_joints (Z).
 *  - Chains (a joint with one child): the paper's rules apply unchanged.  The
 *    only child is the straightest if it is forward (TileJoint visits the four
 *    quadrants of its first slab and closes each: 4 visits, like Table 1);
 *    a single child that turns back (negative, so n_avg = n_in, and backward)
 *    makes an all-backward joint.
 *  - A 6-furcation as in Fig. 3: positives (dot(n0, n_in) > 0) are averaged
 *    with n_in; a positive child can still be backward against n_avg (n^5 in
 *    Fig. 3) and is then tiled onto the incoming slab with the negatives.
 *  - Several children in one quadrant (three or more): the recursion of
 *    Fig. 7c — the child closest to the slab direction (max dot(dir0, t)) is
 *    attached to the slab's quad, the others are classified again in that
 *    child's frame, skipping its transition quadrant, and so on.  Each level
 *    adds one TileJoint call of 3 quadrant visits.
 *  - A child that falls into the skipped quadrant `from` of a nested call
 *    goes to the neighbouring quadrant nearer to it by angle.
 *  - Children nearly parallel to each other land in the same quadrant and
 *    are chained as above; the mesh stays a 2-manifold, the surface near the
 *    joint may narrow (as the paper says for several children per quadrant).
 *    A child along the slab axis (no azimuth: |x|, |y| < 1e-12 for the unit
 *    dir_0 against u and w) is put in quadrant 0; rounding noise in its
 *    azimuth (1e-17, as random trees produce) does not decide.
 *  - Forward or backward rule per attachment: chosen by the sign of
 *    dot(dir0(C), t) against the frame of the slab it attaches to.  At the
 *    first level this is the paper's per-group rule; in nested calls it avoids
 *    mirrored frames.
 *  - A one-slab segment whose end joint has backward children: its only slab
 *    was already emitted (as the first slab of the segment), so the backward
 *    children are attached to that slab's existing quads, replacing them in
 *    place.  A quad of that slab may meanwhile have been replaced by a
 *    sibling's transition patch; each slot therefore records which slab's quad
 *    now stands in it ("occupant", followed with path compression), and the
 *    new child is attached to that quad with that slab's frame.
 *  - Up vector across the joint square J -> N of the straightest child: the
 *    minimal rotation between the ring normals (see tile_segment); along
 *    segments and into a branch's first slab: double reflection.
 *  - Branches near a corner of the joint square: where the forward branches
 *    of a joint (two or more besides the straightest, none backward) — or
 *    the children of an all-backward joint (two or more, all on the
 *    incoming slab; before, children on the square's corners grew out of a
 *    sibling's transition quad, warped enough that its other diagonal cut
 *    its neighbours) — have
 *    one within CORNER_DEG of a quadrant boundary or in the quadrant the
 *    straightest leans into, the incoming segment's squares after its first
 *    slab turn about their axes, growing to the turn psi at the joint square
 *    that empties the lean quadrant and brings the branches nearest to their
 *    quadrants' middles (center_branches).  Counts are unchanged.
 *  - Twist statistic: the rotation left between consecutive SQUARES after
 *    removing the minimal rotation between their normals; the first slab of
 *    a non-straightest child starts from a hole, not a square, and is not
 *    measured.  Since V0 - V2 = 2 s r u and the square's normal is n, the
 *    frames measure exactly the ring geometry. */
#include "derived.h"
#include "grow_internal.h"
#include "frames.h"
#include "tree_internal.h"
#include "vec3.h"

#include <string.h>

#define NONE UINT32_MAX
#define FROM_NONE 4u

/* The per-section step is inlined into both of its callers (the loop and the
 * last section): out of line, its state would live in memory. */
#if defined(__GNUC__)
#define HOT_INLINE static inline __attribute__((always_inline))
#else
#define HOT_INLINE static inline
#endif

/* A slab that may host children: every segment's first slab (index = segment)
 * plus one temporary record for the last slab of the segment being tiled. */
typedef struct rec {
    uint32_t a[4];    /* A ring corners, by quadrant order                   */
    uint32_t b;       /* B ring: square b..b+3                               */
    uint32_t face[4]; /* face slot per quadrant, NONE until emitted          */
    int32_t occ[4];   /* occupant of the slot: -1 = this slab's own quad      */
    uint8_t occq[4];  /* ... else slab occ[k], its quadrant occq[k]           */
    uint8_t ok1;      /* d1 is the direction of slab 1 (not degenerate)       */
    double t[3], u[3];/* frame of the slab's quadrants                       */
    double u1[3];     /* up vector of the B square (continues the segment)   */
    double d0[3];     /* the segment's dir_0 (set with its first slab)        */
    double n1[3], d1[3]; /* n_1 of the B square, dir_1 (segments of >= 3
                          * sections): computed with the square, the
                          * segment's own tiling continues from them */
} rec;

typedef struct jframe { /* one TileJoint(G, slab, from) call */
    int32_t host;      /* rec index of the slab */
    int32_t head[4];   /* G split by quadrant: lists through tiler.next */
    uint8_t from, k, top;
} jframe;

typedef struct tiler {
    tt_context *ctx;
    const tt_tree *t;
    tt_mesh *m;
    int caps;
    tt_straightest crit;
    double s;
    uint32_t nv, nf;
    rec *rec;
    int32_t cur;           /* segment being tiled (owner of the temporary slab) */
    tt_child_ *kids;       /* children of the current joint */
    int32_t *next;         /* list links over kids */
    size_t capkids, capnext;
    jframe *js;
    size_t capjs;
    uint64_t *subtree;
    double top_t[3], top_u[3]; /* frame of the current top-level TileJoint */
    double max_chord2;
    tt_tile_stats st;
} tiler;

/* ---- output ---------------------------------------------------------------- */

/* The square of section x in the frame (n, u) into p[0..11].  The centre is
 * read before the stores (p could alias it as far as the compiler knows). */
static inline void square_at(double *p, const tt_section *x, double s, const double n[3],
                             const double u[3])
{
    double c[3] = {x->c[0], x->c[1], x->c[2]}, sr = s * x->r;
    double cu[3] = {sr * u[0], sr * u[1], sr * u[2]}, cw[3];
    v3_cross(n, cu, cw); /* s r w = n x (s r u) */
    for (int j = 0; j < 3; j++) {
        p[j] = c[j] + cu[j];
        p[3 + j] = c[j] + cw[j];
        p[6 + j] = c[j] - cu[j];
        p[9 + j] = c[j] - cw[j];
    }
}

/* TileTrivially: the four quads (A_k, A_k+1, B_k+1, B_k) of a slab between
 * squares a and b into f[0..15], fs[0..3]. */
static inline void slab_quads(uint32_t *f, int32_t *fs, uint32_t a, uint32_t b, int32_t seg)
{
    /* quad k = (a + k, a + k1, b + k1, b + k), k1 = (k + 1) mod 4, in groups
     * of four a + off, b + off (compilers can make vector additions of it) */
    static const uint32_t off[16] = {0, 1, 1, 0, 1, 2, 2, 1, 2, 3, 3, 2, 3, 0, 0, 3};
    for (int j = 0; j < 16; j += 4) {
        f[j] = a + off[j], f[j + 1] = a + off[j + 1];
        f[j + 2] = b + off[j + 2], f[j + 3] = b + off[j + 3];
    }
    for (int k = 0; k < 4; k++)
        fs[k] = seg;
}

static uint32_t ring(tiler *T, const tt_section *sec, const double n[3], const double u[3])
{
    square_at(T->m->points + 3 * (size_t)T->nv, sec, T->s, n, u);
    uint32_t b = T->nv;
    T->nv += 4;
    return b;
}

static void put(tiler *T, uint32_t slot, uint32_t a, uint32_t b, uint32_t c, uint32_t d,
                int32_t seg)
{
    uint32_t *f = T->m->faces + 4 * (size_t)slot;
    f[0] = a, f[1] = b, f[2] = c, f[3] = d;
    T->m->face_segment[slot] = seg;
}

static uint32_t quad(tiler *T, uint32_t a, uint32_t b, uint32_t c, uint32_t d, int32_t seg)
{
    uint32_t id = T->nf++;
    put(T, id, a, b, c, d, seg);
    return id;
}

/* TileTrivially with the slots recorded in face[4] (the root's first slab). */
static void trivial(tiler *T, uint32_t a, uint32_t b, int32_t seg, uint32_t face[4])
{
    uint32_t id = T->nf;
    slab_quads(T->m->faces + 4 * (size_t)id, T->m->face_segment + id, a, b, seg);
    for (uint32_t k = 0; k < 4; k++)
        face[k] = id + k;
    T->nf = id + 4;
}

static void twist(tiler *T, const double nA[3], const double uA[3], const double nB[3],
                  const double uB[3])
{
    double c2 = tt_twist_chord2_(nA, uA, nB, uB);
    if (c2 > T->max_chord2)
        T->max_chord2 = c2;
}

/* ---- TileTree step 1: the squares along a segment --------------------------- */

/* The frame walking along one segment, with the output counters in locals
 * (the hot loop: stores to the face array could alias T->nv as far as the
 * compiler knows, a local that does not escape cannot be aliased). */
typedef struct walk {
    double d[3];       /* direction of the slab ending at the current section */
    int ok;            /* ... not degenerate (else d is the previous slab's)   */
    double n[3], u[3]; /* normal and up vector of the current square          */
    uint32_t ring;     /* the current square                                  */
    uint32_t nv, nf;
    double mc, s;      /* largest twist chord^2 so far, ring scale            */
    double *pts;
    uint32_t *fcs;
    int32_t *fsg;
} walk;

/* Section 1 of a segment (its square exists): the direction of slab 1 and
 * the frame of square 1 (section1 computed them with the square). */
static void walk_start(const tiler *T, walk *W, const rec *R0)
{
    W->ok = R0->ok1;
    v3_copy(R0->d1, W->d);
    v3_copy(R0->n1, W->n);
    v3_copy(R0->u1, W->u);
    W->ring = R0->b;
    W->nv = T->nv, W->nf = T->nf;
    W->mc = T->max_chord2, W->s = T->s;
    W->pts = T->m->points, W->fcs = T->m->faces, W->fsg = T->m->face_segment;
}

/* The square of the next section x with normal n: its up vector by one
 * double-reflection step from the current square along the slab direction
 * W->d, the twist between the two squares, and (quads) TileTrivially of the
 * slab between them.  Returns the square left behind. */
HOT_INLINE uint32_t walk_to(walk *W, const tt_section *x, const double n[3], int32_t seg,
                               int quads)
{
    double u[3], d[3] = {0, 0, 0};
    if (W->ok)
        v3_copy(W->d, d);
    tt_rmf_rotate_(d, W->n, W->u, n, u); /* the drift: see walk_inner */
    double tw = tt_twist_chord2_perp_(W->n, W->u, n, u);
    if (tw > W->mc)
        W->mc = tw;
    square_at(W->pts + 3 * (size_t)W->nv, x, W->s, n, u);
    uint32_t prev = W->ring;
    W->ring = W->nv;
    W->nv += 4;
    if (quads) {
        slab_quads(W->fcs + 4 * (size_t)W->nf, W->fsg + W->nf, prev, W->ring, seg);
        W->nf += 4;
    }
    v3_copy(n, W->n);
    v3_copy(u, W->u);
    return prev;
}

/* Sections 2 .. m-2 of a segment of m >= 3 sections: n_i = norm(dir_{i-1} +
 * dir_i) (eq. 1-2) and TileTrivially for slabs 1 .. m-3.  Afterwards W->d is
 * the direction of the segment's last non-degenerate slab (dir_0 if none):
 * dir_{m-2} = n_{m-1} (eq. 1-2), the n_in of its end joint.
 * In blocks of WALK_BLOCK sections, two passes: first the directions and
 * normals (two square roots and divisions deep, independent from section to
 * section), then the up vectors and squares (one short chain through the up
 * vector).  Interleaved in one pass the two chains follow each other, as a
 * whole section does not fit in the processor's reorder window.  The up
 * vector is rotated by the orthogonal R of each step and made unit and
 * perpendicular again once per block (tt_frame_fix_): between two fixes it
 * drifts by rounding only, 1e-15 at most (the twist measure assumes u
 * perpendicular to n: its error is the square of that). */
#define WALK_BLOCK 32
static void walk_inner(walk *Wout, const tt_section *sec, uint32_t m, int32_t seg)
{
    /* a local copy: *Wout lives in memory (it survives calls), this one
     * can stay in registers */
    walk Wl = *Wout, *W = &Wl;
    double dir[WALK_BLOCK][3], nrm[WALK_BLOCK][3];
    unsigned char ok[WALK_BLOCK];
    for (uint32_t i0 = 2; i0 + 1 < m; i0 += WALK_BLOCK) {
        uint32_t nb = m - 1 - i0 < WALK_BLOCK ? m - 1 - i0 : WALK_BLOCK;
        double dp[3]; /* a copy, not a pointer into *W (keeps *W in registers) */
        v3_copy(W->d, dp);
        for (uint32_t j = 0; j < nb; j++) {
            const tt_section *x = &sec[i0 + j];
            ok[j] = (unsigned char)tt_slab_dir_(&x[0], &x[1], dir[j]);
            if (!ok[j])
                v3_copy(dp, dir[j]);
            tt_normal_between_(dp, dir[j], nrm[j]);
            v3_copy(dir[j], dp);
        }
        for (uint32_t j = 0; j < nb; j++) {
            walk_to(W, &sec[i0 + j], nrm[j], seg, 1);
            v3_copy(dir[j], W->d);
            W->ok = ok[j];
        }
        tt_frame_fix_(W->n, W->u);
    }
    *Wout = Wl;
}

/* The last square's up vector fixed (see walk_inner), the counters back. */
static void walk_end(tiler *T, walk *W)
{
    tt_frame_fix_(W->n, W->u);
    T->nv = W->nv, T->nf = W->nf, T->max_chord2 = W->mc;
}

/* Normal n1 of section 1 of segment c (eq. 2; n_avg if section 1 is a
 * joint) into C->n1, with the direction of slab 1 (C->d1, C->ok1). */
static void section1(const tiler *T, int32_t c, const double d0[3], rec *C)
{
    const tt_segment *g = &T->t->seg[c];
    const tt_section *s = T->t->sec + g->first;
    C->ok1 = 0;
    v3_copy(d0, C->d1);
    if (g->count >= 3) {
        C->ok1 = (uint8_t)tt_slab_dir_(&s[1], &s[2], C->d1);
        tt_normal_between_(d0, C->d1, C->n1);
    } else if (g->first_child >= 0) {
        tt_joint_navg_(T->t, c, d0, C->n1); /* n_in of a one-slab segment = its dir_0 */
    } else {
        v3_copy(d0, C->n1);
    }
}

static void rec_init(rec *R, const double t[3], const double u[3], const double u1[3])
{
    for (int k = 0; k < 4; k++) {
        R->face[k] = NONE;
        R->occ[k] = -1;
        R->occq[k] = 0;
    }
    v3_copy(t, R->t);
    v3_copy(u, R->u);
    v3_copy(u1, R->u1);
}

/* ---- TileJoint ------------------------------------------------------------ */

/* Step 1: split list G into quadrants of the frame (t, u), skipping `from`. */
static void classify(tiler *T, int32_t list, const double t[3], const double u[3], unsigned from,
                     int32_t head[4])
{
    double w[3];
    v3_cross(t, u, w);
    int32_t tail[4] = {-1, -1, -1, -1};
    for (int k = 0; k < 4; k++)
        head[k] = -1;
    for (int32_t i = list, nx; i >= 0; i = nx) {
        nx = T->next[i];
        const double *d = T->kids[i].dir0;
        /* quadrant k spans angles [k 90, (k+1) 90) from u towards w; a child
         * along t (no azimuth beyond rounding) goes to quadrant 0 */
        double x = v3_dot(d, u), y = v3_dot(d, w);
        int along_t = fabs(x) < 1e-12 && fabs(y) < 1e-12;
        /* the four conditions exclude each other; none holds for x = y = 0
         * (quadrant 0).  Summed, not branched on: the quadrant of a child
         * is as good as random to a branch predictor */
        unsigned k = 1u * ((x <= 0) & (y > 0)) + 2u * ((y <= 0) & (x < 0)) +
                     3u * ((x >= 0) & (y < 0));
        if (along_t)
            k = 0;
        if (k == from) { /* the caller's quadrant: to the nearer neighbour */
            /* angle within the quadrant below 45 degrees: nearer to quadrant k-1 */
            double along = (k & 1) ? fabs(y) : fabs(x), across = (k & 1) ? fabs(x) : fabs(y);
            k = across < along ? (from + 3) & 3 : (from + 1) & 3;
        }
        T->next[i] = -1;
        if (tail[k] < 0)
            head[k] = i;
        else
            T->next[tail[k]] = i;
        tail[k] = i;
    }
}

/* The slab whose quad now stands in slot k of slab h (path-compressed). */
static void resolve(tiler *T, int32_t h, unsigned k, int32_t *rh, unsigned *rk)
{
    int32_t x = h;
    unsigned q = k;
    while (T->rec[x].occ[q] >= 0) {
        int32_t nx = T->rec[x].occ[q];
        q = T->rec[x].occq[q];
        x = nx;
    }
    /* compress: every slot on the path points at the end */
    int32_t y = h;
    unsigned p = k;
    while (T->rec[y].occ[p] >= 0 && !(T->rec[y].occ[p] == x && T->rec[y].occq[p] == q)) {
        int32_t ny = T->rec[y].occ[p];
        unsigned np = T->rec[y].occq[p];
        T->rec[y].occ[p] = x;
        T->rec[y].occq[p] = (uint8_t)q;
        y = ny;
        p = np;
    }
    *rh = x;
    *rk = q;
}

/* Steps (c)-(d): attach child kids[ci] to quad q of slab R (frame t, u).
 * Builds the child's first slab: hole corners h, square X at its section 1. */
static unsigned attach(tiler *T, size_t ci, int32_t R, unsigned q, const double t[3],
                       const double u[3])
{
    const tt_child_ *K = &T->kids[ci];
    const rec *H = &T->rec[R];
    uint32_t qa = H->a[q], qb = H->a[(q + 1) & 3], qc = H->b + ((q + 1) & 3), qd = H->b + q;
    rec *C = &T->rec[K->seg];
    double uc[3];
    unsigned mod;
    if (v3_dot(K->dir0, t) >= 0) { /* FORWARD rule */
        C->a[q] = qa, C->a[(q + 1) & 3] = qb, C->a[(q + 2) & 3] = qc, C->a[(q + 3) & 3] = qd;
        tt_rotate_min_(t, K->dir0, u, uc);
        mod = (q + 2) & 3;
    } else { /* BACKWARD rule */
        C->a[(1u - q) & 3] = qa, C->a[(2u - q) & 3] = qb, C->a[(3u - q) & 3] = qc,
        C->a[(4u - q) & 3] = qd;
        double mt[3] = {-t[0], -t[1], -t[2]};
        tt_rotate_min_(mt, K->dir0, u, uc);
        mod = (5u - q) & 3;
    }
    tt_frame_fix_(K->dir0, uc);
    const tt_segment *g = &T->t->seg[K->seg];
    const tt_section *s = T->t->sec + g->first;
    double u1[3];
    section1(T, K->seg, K->dir0, C);
    const double *n1 = C->n1;
    tt_rmf_step_(s[0].c, K->dir0, uc, s[1].c, n1, u1);
    C->b = ring(T, &s[1], n1, u1);
    rec_init(C, K->dir0, uc, u1);
    T->st.branches++;
    return mod;
}

/* TileJoint(G, slab h, from) for an empty G: (a) in every quadrant but
 * `from` (the closing patches, or the quad already there); the frame
 * loop below without a frame (the usual case: a branch with no sibling in
 * its quadrant, a joint whose only forward child is the straightest). */
static void close_quadrants(tiler *T, int32_t h, unsigned from)
{
    /* the quadrants in order, without `from` (a table, not a branch per
     * quadrant on a `from` that changes from call to call) */
    static const uint8_t order[5][4] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}, {0, 1, 2, 3}};
    rec *H = &T->rec[h];
    int32_t owner = h < (int32_t)T->t->nseg ? h : T->cur;
    unsigned nq = from == FROM_NONE ? 4 : 3;
    T->st.tilejoint_visits += nq;
    for (unsigned j = 0; j < nq; j++) {
        unsigned k = order[from][j];
        if (H->face[k] == NONE)
            H->face[k] = quad(T, H->a[k], H->a[(k + 1) & 3], H->b + ((k + 1) & 3), H->b + k, owner);
    }
}

static tt_status tile_joint(tiler *T, int32_t list, size_t nlist, int32_t host, const double t[3],
                            const double u[3])
{
    if (list < 0) {
        close_quadrants(T, host, FROM_NONE);
        return TT_OK;
    }
    if (!tt_grow_(T->ctx, (void **)&T->js, &T->capjs, nlist + 2, sizeof *T->js))
        return tt_error(T->ctx, TT_ERR_NOMEM, "tile: out of memory for a joint of %zu children",
                        nlist);
    v3_copy(t, T->top_t);
    v3_copy(u, T->top_u);
    size_t n = 1;
    jframe *F = &T->js[0];
    F->host = host, F->from = FROM_NONE, F->k = 0, F->top = 1;
    classify(T, list, t, u, FROM_NONE, F->head);
    while (n) {
        F = &T->js[n - 1];
        if (F->k == F->from)
            F->k++;
        if (F->k >= 4) {
            n--;
            continue;
        }
        unsigned k = F->k++;
        T->st.tilejoint_visits++;
        int32_t hidx = F->host;
        rec *H = &T->rec[hidx];
        int32_t owner = hidx < (int32_t)T->t->nseg ? hidx : T->cur;
        if (F->head[k] < 0) { /* (a) closing patch (or keep the quad already there) */
            if (H->face[k] == NONE)
                H->face[k] = quad(T, H->a[k], H->a[(k + 1) & 3], H->b + ((k + 1) & 3), H->b + k,
                                  owner);
            continue;
        }
        const double *ft = F->top ? T->top_t : H->t, *fu = F->top ? T->top_u : H->u;
        /* (b)-(c) the child closest to the slab direction leaves Q_k */
        int32_t best = -1, bprev = -1;
        double bd = -3;
        for (int32_t i = F->head[k], prev = -1; i >= 0; prev = i, i = T->next[i]) {
            double d = v3_dot(T->kids[i].dir0, ft);
            if (d > bd) {
                bd = d, best = i, bprev = prev;
            }
        }
        if (bprev < 0)
            F->head[k] = T->next[best];
        else
            T->next[bprev] = T->next[best];
        int32_t rest = F->head[k];
        F->head[k] = -1;
        /* (d) transition patch into this quadrant's slot */
        int32_t R;
        unsigned q;
        resolve(T, hidx, k, &R, &q);
        const double *rt = ft, *ru = fu;
        if (R != hidx || q != k)
            rt = T->rec[R].t, ru = T->rec[R].u;
        unsigned mod = attach(T, (size_t)best, R, q, rt, ru);
        int32_t cseg = T->kids[best].seg;
        rec *C = &T->rec[cseg];
        H = &T->rec[hidx];
        uint32_t slot = H->face[k];
        if (slot == NONE)
            slot = H->face[k] = T->nf++;
        C->face[mod] = slot;
        put(T, slot, C->a[mod], C->a[(mod + 1) & 3], C->b + ((mod + 1) & 3), C->b + mod, cseg);
        T->rec[R].occ[q] = cseg;
        T->rec[R].occq[q] = (uint8_t)mod;
        /* (e) TileJoint(Q_k, C's first slab, modify(k)) */
        if (rest < 0) {
            close_quadrants(T, cseg, mod);
            continue;
        }
        jframe *G = &T->js[n++];
        G->host = cseg, G->from = (uint8_t)mod, G->k = 0, G->top = 0;
        classify(T, rest, C->t, C->u, mod, G->head);
    }
    return TT_OK;
}

/* ---- branches off the corners of the joint square ----------------------------
 * A branch leaves through the quad of its quadrant; one whose azimuth lies near
 * a corner of the joint square (a quadrant boundary) leaves half beside its
 * hole, and its first slab folds over the neighbouring quad (children at the
 * square's corners: a 4-furcation whose children lie along the up vector's
 * axes).  A branch in the quadrant the straightest child leans into (the
 * azimuth its first slab tilts towards, where that slab is shortest) folds
 * over the straightest's next slab (5- and 6-stars).  Where the worst branch
 * of a joint lies within CORNER_DEG of a corner, or a branch shares the
 * straightest's lean quadrant, the squares of the incoming segment after its
 * first slab are turned about their axes, by 0 at square 2 growing to psi at
 * the joint square, psi the turn that leaves the fewest branches in the lean
 * quadrant and then brings them nearest to their quadrants' middles.  The
 * first slab stays (its squares may carry siblings' holes). */
#define CORNER_DEG 15.0

/* The largest distance (degrees) of a branch's azimuth from its quadrant's
 * middle when the frame is turned by psi (degrees). */
static double worst_offset(const double *az, size_t n, double psi)
{
    double worst = 0;
    for (size_t i = 0; i < n; i++) {
        double a = fmod(az[i] - psi, 90.0);
        if (a < 0)
            a += 90.0;
        double d = fabs(a - 45.0);
        if (d > worst)
            worst = d;
    }
    return worst;
}

static int quadrant_of(double az, double psi)
{
    double a = fmod(az - psi, 360.0);
    if (a < 0)
        a += 360.0;
    return (int)(a / 90.0) & 3;
}

/* Branches in the quadrant the straightest leans into (NAN: none). */
static size_t in_lean(const double *az, size_t n, double lean, double psi)
{
    if (isnan(lean))
        return 0;
    int q = quadrant_of(lean, psi);
    size_t c = 0;
    for (size_t i = 0; i < n; i++)
        c += quadrant_of(az[i], psi) == q;
    return c;
}

/* Direction d's azimuth (degrees) in the joint square's frame (u, w = n_avg
 * x u), its components along u and w into xy. */
static double azimuth_deg(const double d[3], const double u[3], const double w[3], double xy[2])
{
    xy[0] = v3_dot(d, u);
    xy[1] = v3_dot(d, w);
    return atan2(xy[1], xy[0]) * (180.0 / 3.14159265358979323846);
}

static void center_branches(tiler *T, const tt_joint_ *J, size_t nk, uint32_t nv2, uint32_t m,
                            double uJ[3])
{
    double az[64], w[3];
    size_t n = 0;
    v3_cross(J->n_avg, uJ, w);
    for (size_t i = 0; i < nk && n < 64; i++) {
        if ((long)i == J->straightest || (!T->kids[i].forward && J->straightest >= 0))
            continue; /* an all-backward joint: its children (all on the
                       * incoming slab) are centred too */
        double xy[2], a = azimuth_deg(T->kids[i].dir0, uJ, w, xy);
        if (fabs(xy[0]) >= 1e-9 || fabs(xy[1]) >= 1e-9) /* along n_avg: no azimuth */
            az[n++] = a;
    }
    /* the straightest's lean: the azimuth its first slab tilts towards */
    double lean = NAN;
    if (J->straightest >= 0) {
        double xy[2], a = azimuth_deg(T->kids[J->straightest].dir0, uJ, w, xy);
        if (xy[0] * xy[0] + xy[1] * xy[1] > 0.03) /* tilted more than 10 degrees */
            lean = a;
    }
    if (n < 2 || (worst_offset(az, n, 0) < 45.0 - CORNER_DEG && in_lean(az, n, lean, 0) == 0))
        return;
    double best = 0, bw = worst_offset(az, n, 0);
    size_t bl = in_lean(az, n, lean, 0);
    for (int k = -44; k <= 45; k++) { /* whole degrees, the smallest turn on ties */
        double o = worst_offset(az, n, k);
        size_t l = in_lean(az, n, lean, k);
        if (l < bl || (l == bl && (o < bw - 1e-9 || (o < bw + 1e-9 && fabs((double)k) < fabs(best))))) {
            bw = o;
            bl = l;
            best = k;
        }
    }
    if (best == 0)
        return;
    double psi = best * (3.14159265358979323846 / 180.0);
    for (uint32_t i = 2; i < m; i++) {
        double a = psi * (double)(i - 1) / (double)(m - 2), ca = cos(a), sa = sin(a);
        double *p = T->m->points + 3 * (size_t)(nv2 + 4 * (i - 2)), c[3] = {0, 0, 0}, e[4][3];
        for (int k = 0; k < 4; k++)
            v3_add(c, p + 3 * k, c);
        v3_scale(c, 0.25);
        for (int k = 0; k < 4; k++)
            v3_sub(p + 3 * k, c, e[k]);
        for (int k = 0; k < 4; k++)
            for (int j = 0; j < 3; j++)
                p[3 * k + j] = c[j] + ca * e[k][j] + sa * e[(k + 1) & 3][j];
    }
    double ca = cos(psi), sa = sin(psi), u[3];
    for (int j = 0; j < 3; j++)
        u[j] = ca * uJ[j] + sa * w[j];
    tt_frame_fix_(J->n_avg, u);
    v3_copy(u, uJ);
    double step = 2.0 * sin(0.5 * fabs(psi) / (double)(m - 2));
    if (step * step > T->max_chord2)
        T->max_chord2 = step * step;
}

/* ---- TileTree ------------------------------------------------------------- */

/* TileTree(S) for one segment whose first slab exists: step 1 (slabs 2..),
 * step 2 (its end joint: the first slabs of its children).  Step 3, the
 * children's own TileTree, follows from the caller's order (see tt_tile). */
static tt_status tile_segment(tiler *T, int32_t s, const double d0[3])
{
    const tt_tree *t = T->t;
    const tt_segment *g = &t->seg[s];
    const tt_section *sec = t->sec + g->first;
    uint32_t m = g->count;
    int has_kids = g->first_child >= 0;
    tt_joint_ J;
    memset(&J, 0, sizeof J);
    size_t nk = 0;
    T->cur = s;
    const rec *R0 = &T->rec[s];
    uint32_t jb = R0->b, lasta = NONE;
    double uJ[3], n_in[3];
    v3_copy(R0->u1, uJ);
    v3_copy(d0, n_in); /* one slab: the last slab direction is dir_0 */
    walk W;
    uint32_t nv2 = T->nv; /* square 2 of this segment, if m >= 3 */
    if (m >= 3) { /* squares 2 .. m-2; the last one needs the joint's n_avg */
        walk_start(T, &W, R0);
        walk_inner(&W, sec, m, s);
        v3_copy(W.d, n_in);
    }
    if (has_kids) { /* kids[] and next[] grow when a joint has more children */
        while (!tt_joint_classify_(t, s, n_in, T->crit, T->subtree, T->kids, T->capkids, &J)) {
            nk = tt_child_count_(t, s);
            if (!tt_grow_(T->ctx, (void **)&T->kids, &T->capkids, nk, sizeof *T->kids) ||
                !tt_grow_(T->ctx, (void **)&T->next, &T->capnext, nk, sizeof *T->next))
                return tt_error(T->ctx, TT_ERR_NOMEM, "tile: out of memory for %zu children",
                                nk);
        }
        nk = J.count;
    }
    if (m >= 3) { /* the last square: normal n_avg at a joint, dir_{m-2} at a leaf;
                   * its slab waits for the backward children, if any */
        lasta = walk_to(&W, &sec[m - 1], has_kids ? J.n_avg : W.d, s, !has_kids || J.backward == 0);
        walk_end(T, &W);
        jb = W.ring;
        v3_copy(W.u, uJ);
        if (has_kids && ((J.backward == 0 && nk >= 3) || (J.straightest < 0 && nk >= 2)))
            center_branches(T, &J, nk, nv2, m, uJ);
    }
    if (!has_kids) {
        T->st.leaves++;
        if (T->caps)
            quad(T, jb, jb + 1, jb + 2, jb + 3, s);
        return TT_OK;
    }
    T->st.joints++;
    if (nk >= 2)
        T->st.branching_joints++;
    else
        T->st.chains++;
    if (nk >= 2 && J.straightest >= 0)
        T->st.straightest++;
    T->st.backward += J.backward;
    tt_status st;
    /* the groups as lists through T->next in sibling order, [0] backward,
     * [1] forward but the straightest (one pass: the branches of a loop
     * over the children are as good as random to a branch predictor); and
     * 3. of TileTree: every child's dir_0 into its record, where its own
     * TileTree starts */
    int32_t list[2] = {-1, -1}, tail[2] = {-1, -1};
    for (size_t i = 0; i < nk; i++) {
        const tt_child_ *K = &T->kids[i];
        v3_copy(K->dir0, T->rec[K->seg].d0);
        T->next[i] = -1;
        if ((long)i == J.straightest)
            continue;
        int f = K->forward != 0;
        if (tail[f] < 0)
            list[f] = (int32_t)i;
        else
            T->next[tail[f]] = (int32_t)i;
        tail[f] = (int32_t)i;
    }
    /* 2(a) backward children onto the last slab of S */
    if (J.backward) {
        int32_t host = s;
        if (m >= 3) { /* the last slab has no quads yet: a temporary record */
            host = (int32_t)t->nseg;
            rec *L = &T->rec[host];
            for (uint32_t k = 0; k < 4; k++)
                L->a[k] = lasta + k;
            L->b = jb;
            rec_init(L, J.n_avg, uJ, uJ);
        }
        if ((st = tile_joint(T, list[0], J.backward, host, J.n_avg, uJ)))
            return st;
    }
    /* 2(b) forward children onto the first slab of the straightest */
    if (J.straightest >= 0) {
        const tt_child_ *K = &T->kids[J.straightest];
        const tt_segment *cg = &t->seg[K->seg];
        const tt_section *cs = t->sec + cg->first;
        double u1[3];
        rec *C = &T->rec[K->seg];
        section1(T, K->seg, K->dir0, C);
        const double *n1 = C->n1;
        /* J -> N: the minimal rotation n_avg -> n_1, not the double
         * reflection: n_avg is an average, not the tangent of a curve
         * through the chord J -> N, and the reflection along that chord
         * twisted this slab by up to 30 degrees on random trees (2.6 with
         * this; within segments the double reflection stays). */
        tt_rotate_min_(J.n_avg, n1, uJ, u1);
        tt_frame_fix_(n1, u1);
        for (uint32_t k = 0; k < 4; k++)
            C->a[k] = jb + k;
        C->b = ring(T, &cs[1], n1, u1);
        twist(T, J.n_avg, uJ, n1, u1);
        rec_init(C, J.n_avg, uJ, u1);
        if ((st = tile_joint(T, list[1], J.forward - 1, K->seg, J.n_avg, uJ)))
            return st;
    } else { /* all-backward joint: close J, outward along n_avg */
        T->st.all_backward_joints++;
        quad(T, jb, jb + 1, jb + 2, jb + 3, s);
    }
    return TT_OK;
}

/* ---- public ------------------------------------------------------------------ */

void tt_tile_options_default(tt_tile_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->straightest = TT_STRAIGHTEST_DIRECTION;
    opt->caps = 0;
    opt->ring_scale = 1.0;
}

tt_status tt_tile_bound(tt_context *ctx, const tt_tree *tree, const tt_tile_options *opt,
                        size_t *points, size_t *faces)
{
    /* Q = 4S - B + Z with B = children - (joints - Z): Q = 4S - children + joints,
     * independent of the classification. */
    size_t S = 0, roots = 0, joints = 0, leaves = 0;
    for (size_t i = 0; i < tree->nseg; i++) {
        const tt_segment *g = &tree->seg[i];
        S += g->count - 1;
        roots += g->parent < 0;
        joints += g->first_child >= 0;
    }
    leaves = tree->nseg - joints;
    size_t children = tree->nseg - roots;
    size_t caps = (opt && opt->caps) ? leaves + roots : 0;
    if (S > (SIZE_MAX - caps) / 4 - roots) {
        if (ctx)
            tt_error(ctx, TT_ERR_LIMIT, "tile: tree of %zu slabs is too large", S);
        return TT_ERR_LIMIT;
    }
    *points = 4 * S + 4 * roots;
    *faces = 4 * S - children + joints + caps;
    return TT_OK;
}

tt_status tt_tile(tt_context *ctx, const tt_tree *tree, const tt_tile_options *opt_in,
                  tt_mesh *mesh, tt_tile_stats *stats)
{
    double t0 = tt_clock_seconds();
    tt_tile_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        tt_tile_options_default(&opt);
    if (stats)
        memset(stats, 0, sizeof *stats);
    /* The previous content is replaced.  A mesh already owned by ctx keeps
     * its buffers (no reallocation, no page faults when tiling again). */
    if (mesh->ctx_ == ctx) {
        tt_free(ctx, mesh->normals);
        mesh->normals = NULL;
        mesh->point_count = mesh->face_count = 0;
    } else {
        tt_mesh_free(mesh);
    }
    if (!(opt.ring_scale > 0) || !isfinite(opt.ring_scale))
        return tt_error(ctx, TT_ERR_USAGE, "tt_tile: ring_scale %g must be a finite number > 0",
                        opt.ring_scale);
    if (opt.straightest != TT_STRAIGHTEST_DIRECTION && opt.straightest != TT_STRAIGHTEST_DIAMETER &&
        opt.straightest != TT_STRAIGHTEST_SUBTREE)
        return tt_error(ctx, TT_ERR_USAGE, "tt_tile: unknown straightest criterion %d",
                        (int)opt.straightest);
    size_t P, F;
    tt_status st = tt_tile_bound(ctx, tree, &opt, &P, &F);
    if (st)
        return st;
    if ((st = tt_mesh_reserve(ctx, mesh, P, F, 4, 0, 1)))
        return st;
    tiler T;
    memset(&T, 0, sizeof T);
    T.ctx = ctx;
    T.t = tree;
    T.m = mesh;
    T.caps = opt.caps;
    T.crit = opt.straightest;
    T.s = opt.ring_scale;
    /* the per-segment records in the context's scratch: tiling again on the
     * same context reuses mapped pages (10^7 slabs: 300 MB of fresh records
     * page-faulted in every call cost as much as the tiling itself) */
    T.rec = tt_scratch_(ctx, (tree->nseg + 1) * sizeof *T.rec);
    if (!T.rec) {
        st = tt_error(ctx, TT_ERR_NOMEM, "tile: out of memory for %zu segments", tree->nseg);
        goto done;
    }
    if (opt.straightest == TT_STRAIGHTEST_SUBTREE && tree->nseg) {
        T.subtree = tt_alloc(ctx, tree->nseg * sizeof *T.subtree);
        if (!T.subtree) {
            st = tt_error(ctx, TT_ERR_NOMEM, "tile: out of memory for %zu segments", tree->nseg);
            goto done;
        }
        tt_subtree_sections_(tree, T.subtree);
    }
    /* TileTree in segment index order: a topological order of the paper's
     * recursion (a child's index is always greater than its parent's, so its
     * first slab exists when it comes up).  The faces are those of the
     * depth-first recursion; the order follows the tree's storage, which
     * keeps the pass sequential in memory (10^7 slabs: no cache-missing
     * jumps between segments).  No stack at all: any depth is fine. */
    for (size_t r = 0; r < tree->nseg; r++) {
        const tt_segment *g = &tree->seg[r];
        if (g->parent >= 0) {
            if ((st = tile_segment(&T, (int32_t)r, T.rec[r].d0)))
                goto done;
            continue;
        }
        T.st.components++;
        /* the root's first slab: TileTrivially */
        const tt_section *sec = tree->sec + g->first;
        static const double zaxis[3] = {0, 0, 1};
        double d0[3], u0[3], u1[3];
        tt_segment_first_dir_(tree->sec, g, zaxis, d0);
        tt_perpendicular_(d0, u0);
        uint32_t r0 = ring(&T, &sec[0], d0, u0);
        rec *R = &T.rec[r];
        section1(&T, (int32_t)r, d0, R);
        const double *n1 = R->n1;
        tt_rmf_step_(sec[0].c, d0, u0, sec[1].c, n1, u1);
        uint32_t r1 = ring(&T, &sec[1], n1, u1);
        twist(&T, d0, u0, n1, u1);
        rec_init(R, d0, u0, u1);
        for (uint32_t k = 0; k < 4; k++)
            R->a[k] = r0 + k;
        R->b = r1;
        if (T.caps)
            quad(&T, r0 + 3, r0 + 2, r0 + 1, r0, (int32_t)r);
        trivial(&T, r0, r1, (int32_t)r, R->face);
        v3_copy(d0, R->d0);
        if ((st = tile_segment(&T, (int32_t)r, R->d0)))
            goto done;
    }
    if (T.nv != P || T.nf != F) {
        st = tt_error(ctx, TT_ERR_INTERNAL,
                      "tile: produced %u points and %u faces, expected %zu and %zu", T.nv, T.nf,
                      P, F);
        goto done;
    }
    mesh->point_count = P;
    mesh->face_count = F;
    T.st.segments = tree->nseg;
    T.st.cross_sections = tree->nsec;
    T.st.slabs = P / 4 - T.st.components; /* P = 4 S + 4 roots (tt_tile_bound) */
    T.st.vertices = P;
    T.st.quads = F;
    T.st.max_twist_deg = tt_chord2_deg_(T.max_chord2);
done:
    tt_free(ctx, T.subtree);
    tt_free(ctx, T.kids);
    tt_free(ctx, T.next);
    tt_free(ctx, T.js);
    if (st) { /* empty, never half-filled */
        mesh->point_count = mesh->face_count = 0;
        return st;
    }
    T.st.seconds = tt_clock_seconds() - t0;
    if (stats)
        *stats = T.st;
    return TT_OK;
}
