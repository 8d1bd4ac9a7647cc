// The OpenVDB narrow-band route (see peer_openvdb.h): a thin adapter.
#include "peer_openvdb.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

extern "C" void pvdb_mesh_free(pvdb_mesh *m)
{
    if (!m)
        return;
    std::free(m->points);
    std::free(m->tris);
    m->points = nullptr;
    m->tris = nullptr;
    m->npoints = m->ntris = 0;
}

extern "C" int pvdb_mesh_union(size_t nprim, const double *boxes, pvdb_dist_fn dist, void *user,
                               double voxel, double band, pvdb_mesh *out, char err[256])
{
    *out = pvdb_mesh{};
    try {
        openvdb::initialize();
        using clk = std::chrono::steady_clock;
        auto t0 = clk::now();
        const float bg = static_cast<float>(band * voxel);
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(bg);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
        grid->setGridClass(openvdb::GRID_LEVEL_SET);
        auto acc = grid->getAccessor();
        const double pad = band * voxel;
        for (size_t i = 0; i < nprim; i++) {
            const double *b = boxes + 6 * i;
            openvdb::Coord lo, hi;
            for (int k = 0; k < 3; k++) {
                lo[k] = static_cast<int>(std::floor((b[k] - pad) / voxel));
                hi[k] = static_cast<int>(std::ceil((b[3 + k] + pad) / voxel));
            }
            openvdb::Coord c;
            for (c[2] = lo[2]; c[2] <= hi[2]; c[2]++)
                for (c[1] = lo[1]; c[1] <= hi[1]; c[1]++)
                    for (c[0] = lo[0]; c[0] <= hi[0]; c[0]++) {
                        const double p[3] = {c[0] * voxel, c[1] * voxel, c[2] * voxel};
                        const double d = dist(user, i, p);
                        if (d >= pad)
                            continue; // outside this primitive's band
                        // deep inside: clamped, so no other primitive's
                        // positive distance can mark it outside
                        const float f = static_cast<float>(d > -pad ? d : -pad);
                        float old;
                        if (!acc.probeValue(c, old) || f < old)
                            acc.setValue(c, f);
                    }
        }
        openvdb::tools::signedFloodFill(grid->tree());
        auto t1 = clk::now();
        std::vector<openvdb::Vec3s> pts;
        std::vector<openvdb::Vec3I> tri;
        std::vector<openvdb::Vec4I> quad;
        openvdb::tools::volumeToMesh(*grid, pts, tri, quad, 0.0, 0.0);
        auto t2 = clk::now();
        out->active_voxels = grid->activeVoxelCount();
        out->npoints = pts.size();
        out->ntris = tri.size() + 2 * quad.size();
        out->points = static_cast<double *>(std::malloc((3 * out->npoints + 1) * sizeof(double)));
        out->tris = static_cast<uint32_t *>(std::malloc((3 * out->ntris + 1) * sizeof(uint32_t)));
        if (!out->points || !out->tris) {
            pvdb_mesh_free(out);
            std::snprintf(err, 256, "out of memory for the OpenVDB mesh");
            return -1;
        }
        for (size_t i = 0; i < pts.size(); i++)
            for (int k = 0; k < 3; k++)
                out->points[3 * i + k] = pts[i][k];
        size_t t = 0;
        // volumeToMesh's faces wind inward for a level set: reversed here
        for (const auto &q : tri) {
            out->tris[t++] = q[0], out->tris[t++] = q[2], out->tris[t++] = q[1];
        }
        for (const auto &q : quad) {
            out->tris[t++] = q[0], out->tris[t++] = q[2], out->tris[t++] = q[1];
            out->tris[t++] = q[0], out->tris[t++] = q[3], out->tris[t++] = q[2];
        }
        out->seconds_sample = std::chrono::duration<double>(t1 - t0).count();
        out->seconds_mesh = std::chrono::duration<double>(t2 - t1).count();
        return 0;
    } catch (const std::exception &e) {
        pvdb_mesh_free(out);
        std::snprintf(err, 256, "OpenVDB: %s", e.what());
    } catch (...) {
        pvdb_mesh_free(out);
        std::snprintf(err, 256, "OpenVDB: unknown error");
    }
    return -1;
}
