// Thin VTK adapter for centerline polylines: only VTK calls (see the header).
#include "vtk_centerlines.h"
#include "vtp_precheck.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkStringArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

/* Ids a sort can order (no NaN): hostile files fall back to one path per cell. */
static bool finite_ids(vtkDataArray *a)
{
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); i++)
        if (!std::isfinite(a->GetComponent(i, 0)))
            return false;
    return true;
}

static const char *default_array(const char *a) { return a ? a : "MaximumInscribedSphereRadius"; }

extern "C" tt_status tt_vtk_read_lines(tt_context *ctx, const char *path, const char *radius_array,
                                       size_t *npaths, size_t **offsets, double **xyz,
                                       double **radius)
{
    *npaths = 0;
    *offsets = nullptr;
    *xyz = nullptr;
    *radius = nullptr;
    const char *arr = default_array(radius_array);
    FILE *probe = std::fopen(path, "rb");
    if (!probe)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open for reading", path);
    std::fclose(probe);
    // Declared sizes against the file before VTK allocates from them.
    const uint64_t nodes = tt_context_limit(ctx, TT_LIMIT_TREE_NODES);
    if (tt_status pre = tt_vtp_precheck_(ctx, path, nodes, nodes, "--max-nodes"))
        return pre;
    try {
        vtkNew<vtkXMLPolyDataReader> r;
        r->SetFileName(path);
        r->Update();
        if (r->GetErrorCode() != 0)
            return tt_error(ctx, TT_ERR_PARSE, "%s: not a readable VTK XML PolyData file", path);
        vtkPolyData *pd = r->GetOutput();
        if (!pd || !pd->GetPoints() || pd->GetNumberOfLines() == 0)
            return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no lines (centerline paths) in the file", path);
        vtkDataArray *ra = pd->GetPointData()->GetArray(arr);
        if (!ra || ra->GetNumberOfComponents() != 1) {
            std::string have;
            for (int i = 0; i < pd->GetPointData()->GetNumberOfArrays(); i++) {
                const char *n = pd->GetPointData()->GetArrayName(i);
                have += have.empty() ? "" : ", ";
                have += n ? n : "(unnamed)";
            }
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "%s: no 1-component point array \"%s\" (the file has: %s)", path, arr,
                            have.empty() ? "none" : have.c_str());
        }
        vtkCellArray *lines = pd->GetLines();
        std::vector<std::vector<vtkIdType>> cells;
        vtkIdType n;
        const vtkIdType *ids;
        vtkIdType np = pd->GetNumberOfPoints();
        for (lines->InitTraversal(); lines->GetNextCell(n, ids);) {
            for (vtkIdType i = 0; i < n; i++)
                if (ids[i] < 0 || ids[i] >= np)
                    return tt_error(ctx, TT_ERR_PARSE, "%s: line %zu refers to point %lld of %lld",
                                    path, cells.size(), (long long)ids[i], (long long)np);
            cells.emplace_back(ids, ids + n);
        }
        /* vmtkbranchextractor's tracts: join each centerline's tracts in order */
        vtkDataArray *cid = pd->GetCellData()->GetArray("CenterlineIds");
        vtkDataArray *tid = pd->GetCellData()->GetArray("TractIds");
        std::vector<std::vector<vtkIdType>> paths;
        if (cid && tid && cid->GetNumberOfComponents() == 1 && tid->GetNumberOfComponents() == 1 &&
            cid->GetNumberOfTuples() == (vtkIdType)cells.size() &&
            tid->GetNumberOfTuples() == (vtkIdType)cells.size() &&
            pd->GetNumberOfCells() == (vtkIdType)cells.size() && finite_ids(cid) &&
            finite_ids(tid)) {
            std::vector<size_t> order(cells.size());
            for (size_t i = 0; i < order.size(); i++)
                order[i] = i;
            std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
                double cx = cid->GetComponent((vtkIdType)x, 0), cy = cid->GetComponent((vtkIdType)y, 0);
                if (cx != cy)
                    return cx < cy;
                return tid->GetComponent((vtkIdType)x, 0) < tid->GetComponent((vtkIdType)y, 0);
            });
            double last_c = 0;
            for (size_t k = 0; k < order.size(); k++) {
                const std::vector<vtkIdType> &c = cells[order[k]];
                double cc = cid->GetComponent((vtkIdType)order[k], 0);
                if (paths.empty() || cc != last_c)
                    paths.emplace_back();
                last_c = cc;
                std::vector<vtkIdType> &p = paths.back();
                size_t skip = 0;
                if (!p.empty() && !c.empty()) { /* a tract starts where the last one ended */
                    double a[3], b[3];
                    pd->GetPoint(p.back(), a);
                    pd->GetPoint(c[0], b);
                    skip = a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
                }
                p.insert(p.end(), c.begin() + (std::ptrdiff_t)skip, c.end());
            }
        } else {
            paths.swap(cells);
        }
        int ras = 0;
        if (vtkStringArray *sp = vtkStringArray::SafeDownCast(pd->GetFieldData()->GetAbstractArray("SPACE")))
            ras = sp->GetNumberOfValues() > 0 && sp->GetValue(0) == "RAS";
        size_t nl = paths.size(), total = 0;
        for (const auto &p : paths)
            total += p.size();
        size_t *off = (size_t *)tt_calloc(ctx, nl + 1, sizeof(size_t));
        double *x = (double *)tt_calloc(ctx, 3 * (total ? total : 1), sizeof(double));
        double *rad = (double *)tt_calloc(ctx, total ? total : 1, sizeof(double));
        if (!off || !x || !rad) {
            tt_free(ctx, off);
            tt_free(ctx, x);
            tt_free(ctx, rad);
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", path, total);
        }
        size_t k = 0;
        for (size_t c = 0; c < nl; c++) {
            off[c] = k;
            for (vtkIdType id : paths[c]) {
                pd->GetPoint(id, &x[3 * k]);
                if (ras) {
                    x[3 * k] = -x[3 * k];
                    x[3 * k + 1] = -x[3 * k + 1];
                }
                rad[k++] = ra->GetComponent(id, 0);
            }
        }
        off[nl] = k;
        *npaths = nl;
        *offsets = off;
        *xyz = x;
        *radius = rad;
        return TT_OK;
    } catch (const std::exception &e) {
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: VTK failed: %s", path, e.what());
    }
}

static vtkSmartPointer<vtkIntArray> int_cells(const char *name, const int32_t *v, size_t n)
{
    auto a = vtkSmartPointer<vtkIntArray>::New();
    a->SetName(name);
    a->SetNumberOfTuples((vtkIdType)n);
    for (size_t i = 0; i < n; i++)
        a->SetValue((vtkIdType)i, v[i]);
    return a;
}

extern "C" tt_status tt_vtk_write_centerlines(tt_context *ctx, const char *path,
                                              const tt_vtk_lines *L)
{
    char *tmp = nullptr;
    tt_status st = tt_temp_path(ctx, path, &tmp);
    if (st)
        return st;
    bool ok = false;
    try {
        vtkNew<vtkPoints> pts;
        pts->SetDataTypeToDouble();
        size_t total = L->offsets[L->ncells];
        pts->SetNumberOfPoints((vtkIdType)total);
        vtkNew<vtkDoubleArray> ra;
        ra->SetName(default_array(L->radius_array));
        ra->SetNumberOfTuples((vtkIdType)total);
        for (size_t i = 0; i < total; i++) {
            pts->SetPoint((vtkIdType)i, &L->xyz[3 * i]);
            ra->SetValue((vtkIdType)i, L->radius[i]);
        }
        vtkNew<vtkCellArray> lines;
        for (size_t l = 0; l < L->ncells; l++) {
            lines->InsertNextCell((vtkIdType)(L->offsets[l + 1] - L->offsets[l]));
            for (size_t i = L->offsets[l]; i < L->offsets[l + 1]; i++)
                lines->InsertCellPoint((vtkIdType)i);
        }
        vtkNew<vtkPolyData> pd;
        pd->SetPoints(pts);
        pd->SetLines(lines);
        pd->GetPointData()->AddArray(ra);
        if (L->abscissa) {
            vtkNew<vtkDoubleArray> ab;
            ab->SetName("Abscissas");
            ab->SetNumberOfTuples((vtkIdType)total);
            for (size_t i = 0; i < total; i++)
                ab->SetValue((vtkIdType)i, L->abscissa[i]);
            pd->GetPointData()->AddArray(ab);
        }
        const struct { const char *name; const int32_t *v; } cell_arrays[] = {
            {"CenterlineIds", L->centerline_id}, {"TractIds", L->tract_id},
            {"Blanking", L->blanking}, {"GroupIds", L->group_id}};
        for (const auto &c : cell_arrays)
            if (c.v)
                pd->GetCellData()->AddArray(int_cells(c.name, c.v, L->ncells));
        if (L->space) {
            vtkNew<vtkStringArray> sp;
            sp->SetName("SPACE");
            sp->InsertNextValue(L->space);
            pd->GetFieldData()->AddArray(sp);
        }
        vtkNew<vtkXMLPolyDataWriter> w;
        w->SetFileName(tmp);
        w->SetInputData(pd);
        ok = w->Write() == 1 && w->GetErrorCode() == 0;
    } catch (const std::exception &e) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: VTK failed: %s", path, e.what());
    }
    if (!ok) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_IO, "%s: VTK could not write the centerlines", path);
    }
    st = tt_rename_into_place(ctx, tmp, path);
    tt_free(ctx, tmp);
    return st;
}

extern "C" tt_status tt_vtk_write_lines(tt_context *ctx, const char *path, const char *radius_array,
                                        size_t npaths, const size_t *offsets, const double *xyz,
                                        const double *radius)
{
    tt_vtk_lines L = {};
    L.ncells = npaths;
    L.offsets = offsets;
    L.xyz = xyz;
    L.radius = radius;
    L.radius_array = radius_array;
    return tt_vtk_write_centerlines(ctx, path, &L);
}

extern "C" tt_status tt_vtp_read_array(tt_context *ctx, const char *path, const char *name,
                                       double **values, size_t *n, char space[8])
{
    *values = nullptr;
    *n = 0;
    if (space)
        space[0] = 0;
    const uint64_t nodes = tt_context_limit(ctx, TT_LIMIT_TREE_NODES);
    if (tt_status pre = tt_vtp_precheck_(ctx, path, nodes, nodes, "--max-nodes"))
        return pre;
    try {
        vtkNew<vtkXMLPolyDataReader> r;
        r->SetFileName(path);
        r->Update();
        if (r->GetErrorCode() != 0)
            return tt_error(ctx, TT_ERR_PARSE, "%s: not a readable VTK XML PolyData file", path);
        vtkPolyData *pd = r->GetOutput();
        if (space)
            if (vtkStringArray *sp =
                    vtkStringArray::SafeDownCast(pd->GetFieldData()->GetAbstractArray("SPACE")))
                if (sp->GetNumberOfValues() > 0)
                    std::snprintf(space, 8, "%s", sp->GetValue(0).c_str());
        if (!name) { /* the points as stored */
            size_t m = (size_t)pd->GetNumberOfPoints();
            double *v = (double *)tt_calloc(ctx, 3 * (m ? m : 1), sizeof(double));
            if (!v)
                return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
            for (size_t i = 0; i < m; i++)
                pd->GetPoint((vtkIdType)i, &v[3 * i]);
            *values = v;
            *n = m;
            return TT_OK;
        }
        vtkDataArray *a = pd->GetPointData()->GetArray(name);
        if (!a)
            a = pd->GetCellData()->GetArray(name);
        if (!a || a->GetNumberOfComponents() != 1)
            return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no 1-component array \"%s\"", path, name);
        size_t m = (size_t)a->GetNumberOfTuples();
        double *v = (double *)tt_calloc(ctx, m ? m : 1, sizeof(double));
        if (!v)
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
        for (size_t i = 0; i < m; i++)
            v[i] = a->GetComponent((vtkIdType)i, 0);
        *values = v;
        *n = m;
        return TT_OK;
    } catch (const std::exception &e) {
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: VTK failed: %s", path, e.what());
    }
}
