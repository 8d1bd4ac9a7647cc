// cgal_selfint: an independent exact self-intersection count (CGAL's
// Polygon_mesh_processing::self_intersections, exact predicates) of a mesh
// file, for the test suite and the benchmarks; not part of tubetree.
//
//   cgal_selfint MESH.{obj,off}...
//
// Prints one line per file: "FILE faces F d02 N d13 N" — the number of
// intersecting triangle pairs when every quad is split along its 0-2
// diagonal and when split along 1-3 (a triangle mesh: both the same).  CGAL
// counts two triangles that share a vertex or an edge as intersecting when
// they also meet anywhere else (a fold of neighbours counts); the two
// triangles of one quad are a pair like any other.  Exit 0 when every count
// is 0, 1 when some pair was found, 2 on an unreadable file.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

// OBJ ("v x y z", "f a[/..] b c [d]", negative indices) or OFF.
static bool read_mesh(const char *path, std::vector<Point> &pts, std::vector<std::vector<size_t>> &faces)
{
    std::ifstream in(path);
    if (!in)
        return false;
    std::string s(path), line;
    bool off = s.size() > 4 && s.compare(s.size() - 4, 4, ".off") == 0;
    if (off) {
        std::string head;
        size_t nv, nf, ne;
        if (!(in >> head >> nv >> nf >> ne) || head != "OFF")
            return false;
        for (size_t i = 0; i < nv; i++) {
            double x, y, z;
            if (!(in >> x >> y >> z))
                return false;
            pts.emplace_back(x, y, z);
        }
        for (size_t i = 0; i < nf; i++) {
            size_t n;
            if (!(in >> n))
                return false;
            std::vector<size_t> f(n);
            for (auto &v : f)
                if (!(in >> v) || v >= nv)
                    return false;
            faces.push_back(f);
        }
        return true;
    }
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string tag;
        ls >> tag;
        if (tag == "v") {
            double x, y, z;
            if (!(ls >> x >> y >> z))
                return false;
            pts.emplace_back(x, y, z);
        } else if (tag == "f") {
            std::vector<size_t> f;
            std::string tok;
            while (ls >> tok) {
                long i = std::stol(tok.substr(0, tok.find('/')));
                i = i < 0 ? (long)pts.size() + i : i - 1;
                if (i < 0)
                    return false;
                f.push_back((size_t)i);
            }
            faces.push_back(f);
        }
    }
    for (auto &f : faces)
        for (size_t v : f)
            if (v >= pts.size())
                return false;
    return true;
}

// Triangles of the faces: quads split along 0-2 (diag 0) or 1-3 (diag 1),
// larger polygons fanned from their first vertex.
static std::vector<std::array<size_t, 3>> split(const std::vector<std::vector<size_t>> &faces, int diag)
{
    std::vector<std::array<size_t, 3>> t;
    for (const auto &f : faces) {
        if (f.size() == 4 && diag == 1) {
            t.push_back({f[0], f[1], f[3]});
            t.push_back({f[1], f[2], f[3]});
        } else {
            for (size_t k = 1; k + 1 < f.size(); k++)
                t.push_back({f[0], f[k], f[k + 1]});
        }
    }
    return t;
}

static long count_pairs(const std::vector<Point> &pts, const std::vector<std::array<size_t, 3>> &tris)
{
    std::vector<Point> p(pts);
    std::vector<std::array<size_t, 3>> t(tris);
    Mesh m;
    if (!PMP::is_polygon_soup_a_polygon_mesh(t)) {
        PMP::orient_polygon_soup(p, t); // duplicates non-manifold vertices
    }
    PMP::polygon_soup_to_polygon_mesh(p, t, m);
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> out;
    PMP::self_intersections(m, std::back_inserter(out));
    return (long)out.size();
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: cgal_selfint MESH.{obj,off}...\n");
        return 2;
    }
    int rc = 0;
    for (int i = 1; i < argc; i++) {
        std::vector<Point> pts;
        std::vector<std::vector<size_t>> faces;
        if (!read_mesh(argv[i], pts, faces)) {
            std::fprintf(stderr, "cgal_selfint: %s: not a readable OBJ/OFF mesh\n", argv[i]);
            return 2;
        }
        bool quads = false;
        for (const auto &f : faces)
            quads |= f.size() == 4;
        long d02 = count_pairs(pts, split(faces, 0));
        long d13 = quads ? count_pairs(pts, split(faces, 1)) : d02;
        std::printf("%s faces %zu d02 %ld d13 %ld\n", argv[i], faces.size(), d02, d13);
        if (d02 || d13)
            rc = rc ? rc : 1;
    }
    return rc;
}
