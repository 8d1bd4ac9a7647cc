// vtkTubeTreeSurfaceFilter: VTK arrays in, tubetree's C stages, VTK arrays out.
#include "vtkTubeTreeSurfaceFilter.h"

#include "tubetree/modules.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkAbstractArray.h>

#include <string>
#include <vector>

vtkStandardNewMacro(vtkTubeTreeSurfaceFilter);

vtkTubeTreeSurfaceFilter::vtkTubeTreeSurfaceFilter()
    : RadiusArrayName(nullptr), Level(2), Caps(true), Fit(true), Prepare(true),
      MergeTolerance(0.5)
{
    this->SetRadiusArrayName("MaximumInscribedSphereRadius");
}

vtkTubeTreeSurfaceFilter::~vtkTubeTreeSurfaceFilter() { this->SetRadiusArrayName(nullptr); }

void vtkTubeTreeSurfaceFilter::PrintSelf(ostream &os, vtkIndent indent)
{
    this->Superclass::PrintSelf(os, indent);
    os << indent << "RadiusArrayName: " << (this->RadiusArrayName ? this->RadiusArrayName : "(none)")
       << "\n"
       << indent << "Level: " << this->Level << "\n"
       << indent << "Caps: " << this->Caps << "\n"
       << indent << "Fit: " << this->Fit << "\n"
       << indent << "Prepare: " << this->Prepare << "\n"
       << indent << "MergeTolerance: " << this->MergeTolerance << "\n";
}

namespace {

// Everything a run owns, freed on every path out.
struct Run {
    tt_context *ctx = tt_context_create(nullptr);
    tt_params *params = nullptr;
    tt_job *job = nullptr;
    ~Run()
    {
        tt_job_destroy(job);
        tt_params_destroy(params);
        tt_context_destroy(ctx);
    }
};

} // namespace

int vtkTubeTreeSurfaceFilter::RequestData(vtkInformation *, vtkInformationVector **inputVector,
                                          vtkInformationVector *outputVector)
{
    vtkPolyData *input = vtkPolyData::GetData(inputVector[0], 0);
    vtkPolyData *output = vtkPolyData::GetData(outputVector, 0);
    if (!input || !output)
        return 0;
    const char *name = this->RadiusArrayName ? this->RadiusArrayName : "";
    vtkDataArray *radius = input->GetPointData()->GetArray(name);
    if (!radius || radius->GetNumberOfComponents() != 1) {
        vtkErrorMacro(<< "input has no one-component point array '" << name
                      << "' with the radii (set RadiusArrayName)");
        return 0;
    }

    // polylines -> path arrays (offsets, xyz, radius)
    std::vector<size_t> offsets(1, 0);
    std::vector<double> xyz, r;
    vtkCellArray *lines = input->GetLines();
    vtkIdType npts = 0;
    const vtkIdType *ids = nullptr;
    for (lines->InitTraversal(); lines->GetNextCell(npts, ids);) {
        if (npts < 2)
            continue;
        for (vtkIdType i = 0; i < npts; i++) {
            double p[3];
            input->GetPoint(ids[i], p);
            xyz.insert(xyz.end(), p, p + 3);
            r.push_back(radius->GetTuple1(ids[i]));
        }
        offsets.push_back(r.size());
    }
    if (offsets.size() < 2) {
        vtkErrorMacro(<< "input has no polyline of two or more points");
        return 0;
    }

    Run run;
    if (!run.ctx) {
        vtkErrorMacro(<< "out of memory");
        return 0;
    }
    tt_tree *tree = nullptr;
    tt_status st = tt_tree_from_paths(run.ctx, "vtkTubeTreeSurfaceFilter input",
                                      offsets.size() - 1, offsets.data(), xyz.data(), r.data(),
                                      this->MergeTolerance, &tree);
    if (st == TT_OK)
        st = tt_params_create(run.ctx, &run.params);
    if (st == TT_OK)
        st = tt_params_add_stages(run.ctx, run.params, "prepare", "subdivide");
    const std::string level = std::to_string(this->Level);
    if (st == TT_OK)
        st = tt_params_set(run.ctx, run.params, "level", level.c_str());
    if (st == TT_OK)
        st = tt_params_set(run.ctx, run.params, "caps", this->Caps ? "true" : "false");
    if (st == TT_OK)
        st = tt_params_set(run.ctx, run.params, "fit", this->Fit ? "ideal" : "none");
    if (st == TT_OK)
        st = tt_params_set(run.ctx, run.params, "prepare", this->Prepare ? "true" : "false");
    if (st == TT_OK)
        st = tt_job_create(run.ctx, &run.job);
    if (st == TT_OK) {
        tt_job_set_raw_tree(run.job, tree); // the job owns it now
        tree = nullptr;
        st = tt_pipeline_run(run.ctx, run.params, "prepare", "subdivide", run.job);
    }
    tt_tree_destroy(tree);
    const tt_mesh *m = st == TT_OK ? tt_job_final_mesh(run.job) : nullptr;
    if (st != TT_OK || !m || m->face_count == 0) {
        vtkErrorMacro(<< (st != TT_OK ? tt_context_message(run.ctx) : "no surface was made"));
        return 0;
    }
    for (size_t i = 0; i < tt_warning_count(run.ctx); i++)
        vtkWarningMacro(<< tt_warning(run.ctx, i));

    // tt_mesh -> vtkPolyData
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints((vtkIdType)m->point_count);
    for (size_t i = 0; i < m->point_count; i++)
        points->SetPoint((vtkIdType)i, m->points + 3 * i);
    vtkNew<vtkIdTypeArray> conn;
    conn->SetNumberOfValues((vtkIdType)(m->face_count * m->face_size));
    for (size_t i = 0; i < m->face_count * m->face_size; i++)
        conn->SetValue((vtkIdType)i, (vtkIdType)m->faces[i]);
    vtkNew<vtkCellArray> polys;
    polys->SetData((vtkIdType)m->face_size, conn);
    output->SetPoints(points);
    output->SetPolys(polys);
    if (m->normals) {
        vtkNew<vtkFloatArray> normals;
        normals->SetName("Normals");
        normals->SetNumberOfComponents(3);
        normals->SetNumberOfTuples((vtkIdType)m->point_count);
        for (size_t i = 0; i < 3 * m->point_count; i++)
            normals->SetValue((vtkIdType)i, m->normals[i]);
        output->GetPointData()->SetNormals(normals);
    }
    if (m->face_segment) {
        vtkNew<vtkIntArray> seg;
        seg->SetName("SegmentId");
        seg->SetNumberOfValues((vtkIdType)m->face_count);
        for (size_t i = 0; i < m->face_count; i++)
            seg->SetValue((vtkIdType)i, m->face_segment[i]);
        output->GetCellData()->AddArray(seg);
    }
    // coordinates pass through unchanged: so does the input's space tag
    if (vtkAbstractArray *space = input->GetFieldData()->GetAbstractArray("SPACE")) {
        vtkNew<vtkFieldData> fd;
        fd->AddArray(space);
        output->SetFieldData(fd);
    }
    return 1;
}
