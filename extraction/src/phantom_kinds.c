/* The phantom's kinds (extraction.h, tt_phantom_kind): a contrast CT (the
 * default), a CT without contrast, an MR angiogram in arbitrary units with a
 * smooth bias field and bright fat.  The volume carries the modality its
 * DICOM series would (CT or MR), as a scanner's study does. */
#include "tubetree/extraction.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <string.h>

void tt_phantom_options_kind(tt_phantom_options *o, int kind)
{
    o->kind = kind;
    if (kind == TT_PHANTOM_CT_PLAIN) {
        o->vessel_hu = 40.0; /* unenhanced blood below soft tissue */
        o->tissue_hu = 55.0;
        o->bone_hu = 1000.0;
    } else if (kind == TT_PHANTOM_MR) {
        double scale = (900.0 - 200.0) / (350.0 - 60.0);
        o->vessel_hu = 900.0;
        o->tissue_hu = 200.0;
        o->bone_hu = 50.0; /* cortical bone gives little signal */
        o->noise_sigma *= scale;
        o->fat_value = 700.0;
    } else {
        o->vessel_hu = 350.0;
        o->tissue_hu = 60.0;
        o->bone_hu = 1000.0;
    }
}

/* The split kind, before the blur: a tissue gap (a disk GAP_MM thick, two
 * voxels wider than the lumen) across two of the root's children half-way
 * along them; each child's subtree is then a tree of its own. */
#define GAP_MM 4.0
void tt_phantom_kind_gaps_(const tt_phantom_options *o, const tt_tree *tree, tt_volume *v)
{
    if (o->kind != TT_PHANTOM_SPLIT)
        return;
    const tt_segment *segs = tt_tree_segments(tree);
    const tt_section *secs = tt_tree_sections(tree);
    const size_t ns = tt_tree_segment_count(tree);
    double h = fmax(v->spacing[0], fmax(v->spacing[1], v->spacing[2]));
    int gaps = 0;
    for (size_t r = 0; r < ns && gaps == 0; ++r) {
        if (segs[r].parent >= 0)
            continue;
        for (int32_t c = segs[r].first_child; c >= 0 && gaps < 2; c = segs[c].next_sibling, ++gaps) {
            const tt_segment *s = &segs[c];
            const tt_section *A = &secs[s->first + s->count / 2 - (s->count > 2 ? 1 : 0)],
                             *B = &secs[s->first + s->count / 2];
            double m[3], t[3], len = 0;
            for (int a = 0; a < 3; ++a) {
                m[a] = 0.5 * (A->c[a] + B->c[a]);
                t[a] = B->c[a] - A->c[a];
                len += t[a] * t[a];
            }
            len = sqrt(len);
            if (!(len > 0))
                continue;
            for (int a = 0; a < 3; ++a)
                t[a] /= len;
            double rad = fmax(A->r, B->r) + 2.0 * h, reach = rad + GAP_MM;
            double ijk[3];
            tt_volume_lps_to_index(v, m, ijk);
            long lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
                long w = (long)ceil(reach / v->spacing[a]);
                lo[a] = (long)floor(ijk[a]) - w;
                hi[a] = (long)ceil(ijk[a]) + w;
                if (lo[a] < 0) lo[a] = 0;
                if (hi[a] > (long)v->dim[a] - 1) hi[a] = (long)v->dim[a] - 1;
            }
            for (long z = lo[2]; z <= hi[2]; ++z)
                for (long y = lo[1]; y <= hi[1]; ++y)
                    for (long x = lo[0]; x <= hi[0]; ++x) {
                        double q[3], p[3] = {(double)x, (double)y, (double)z}, ax = 0, r2 = 0;
                        tt_volume_index_to_lps(v, p, q);
                        for (int a = 0; a < 3; ++a)
                            ax += (q[a] - m[a]) * t[a];
                        for (int a = 0; a < 3; ++a) {
                            double e = q[a] - m[a] - ax * t[a];
                            r2 += e * e;
                        }
                        if (fabs(ax) <= 0.5 * GAP_MM && r2 <= rad * rad)
                            TT_VOXEL(v, (size_t)x, (size_t)y, (size_t)z) = (float)o->tissue_hu;
                    }
        }
    }
}

/* The vein (o->vein): a straight tube of the root's radius beside the root
 * segment, touching it along its length and running on past both ends,
 * at 0.95 of the vessel's contrast, blurred as the scanner's blur (an error
 * function edge); voxels take the brighter of it and what is there. */
static void add_vein(const tt_phantom_options *o, const tt_tree *tree, tt_volume *v)
{
    if (!tree || !tt_tree_segment_count(tree))
        return;
    const tt_segment *s = tt_tree_segments(tree);
    const tt_section *a = tt_tree_sections(tree) + s[0].first, *b = a + s[0].count - 1;
    double ia[3], ib[3], pa[3], u[3], len = 0;
    tt_volume_lps_to_index(v, a->c, ia);
    tt_volume_lps_to_index(v, b->c, ib);
    for (int k = 0; k < 3; ++k) {
        pa[k] = ia[k] * v->spacing[k];
        u[k] = (ib[k] - ia[k]) * v->spacing[k];
        len += u[k] * u[k];
    }
    len = sqrt(len);
    if (!(len > 0))
        return;
    for (int k = 0; k < 3; ++k)
        u[k] /= len;
    /* sideways: the index axis least along the segment, made normal to it */
    int ax = fabs(u[0]) <= fabs(u[1]) && fabs(u[0]) <= fabs(u[2]) ? 0 : fabs(u[1]) <= fabs(u[2]) ? 1 : 2;
    double e[3] = {0, 0, 0}, el = 0;
    e[ax] = 1;
    for (int k = 0; k < 3; ++k)
        e[k] -= u[ax] * u[k];
    for (int k = 0; k < 3; ++k)
        el += e[k] * e[k];
    el = sqrt(el);
    double rv = a->r, off = a->r + rv, blur = fmax(o->blur_mm, 0.3);
    float contrast = (float)(0.95 * (o->vessel_hu - o->tissue_hu));
    for (size_t z = 0; z < v->dim[2]; ++z)
        for (size_t y = 0; y < v->dim[1]; ++y)
            for (size_t x = 0; x < v->dim[0]; ++x) {
                double q[3] = {(double)x * v->spacing[0] - pa[0] - off * e[0] / el,
                               (double)y * v->spacing[1] - pa[1] - off * e[1] / el,
                               (double)z * v->spacing[2] - pa[2] - off * e[2] / el};
                double t = q[0] * u[0] + q[1] * u[1] + q[2] * u[2], d2 = 0;
                if (t < -0.5 * len || t > 1.5 * len)
                    continue;
                for (int k = 0; k < 3; ++k)
                    d2 += (q[k] - t * u[k]) * (q[k] - t * u[k]);
                double w = 0.5 * (1.0 + erf((rv - sqrt(d2)) / (1.41421356237309505 * blur)));
                float val = (float)o->tissue_hu + contrast * (float)w;
                float *p = &TT_VOXEL(v, x, y, z);
                if (val > *p)
                    *p = val;
            }
}

/* Before the noise: the vein (any kind); MR: multiply by a smooth bias
 * field across the volume and put bright fat in a 3 mm shell 2 mm outside
 * the ball that holds the tree (like subcutaneous fat in TOF). */
void tt_phantom_kind_voxels_(const tt_phantom_options *o, const tt_tree *tree, tt_volume *v)
{
    if (o->vein)
        add_vein(o, tree, v);
    if (o->kind != TT_PHANTOM_MR)
        return;
    double half[3], R = INFINITY;
    for (int a = 0; a < 3; ++a) {
        half[a] = 0.5 * (double)(v->dim[a] ? v->dim[a] - 1 : 0) * v->spacing[a];
        R = fmin(R, half[a]);
    }
    for (size_t z = 0; z < v->dim[2]; ++z)
        for (size_t y = 0; y < v->dim[1]; ++y)
            for (size_t x = 0; x < v->dim[0]; ++x) {
                double u[3] = {(double)x * v->spacing[0] - half[0],
                               (double)y * v->spacing[1] - half[1],
                               (double)z * v->spacing[2] - half[2]};
                double r = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
                float *q = &TT_VOXEL(v, x, y, z);
                if (o->fat_value > 0 && r > R + 2.0 && r < R + 5.0)
                    *q = (float)o->fat_value;
                double b = 1.0 + o->bias * (0.6 * sin(0.5 * M_PI * u[0] / fmax(half[0], 1e-9)) +
                                            0.4 * u[2] / fmax(half[2], 1e-9));
                *q *= (float)b;
            }
}

/* After the noise: MR magnitudes are not negative; the modality goes with
 * the volume. */
tt_status tt_phantom_kind_finish_(tt_context *ctx, const tt_phantom_options *o, tt_volume *v)
{
    size_t n = tt_volume_voxel_count(v);
    if (o->kind == TT_PHANTOM_MR)
        for (size_t i = 0; i < n; ++i)
            v->data[i] = fabsf(v->data[i]);
    tt_volume_meta *m = NULL;
    tt_status st = tt_volume_meta_create(ctx, &m);
    if (st)
        return st;
    strcpy(m->modality, o->kind == TT_PHANTOM_MR ? "MR" : "CT");
    tt_volume_meta_free(v->meta);
    v->meta = m;
    return TT_OK;
}
