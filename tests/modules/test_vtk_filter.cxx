// vtkTubeTreeSurfaceFilter in a real VTK pipeline (C++ because VTK is; kept
// minimal).  Prints "N passed, N failed"; exit status 0 when all passed.
#include "vtkTubeTreeSurfaceFilter.h"

#include <vtkArrayCalculator.h>
#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkFeatureEdges.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTriangleFilter.h>
#include <vtkTrivialProducer.h>

#include <cmath>
#include <cstdio>
#include <vector>

static int failures = 0, passes = 0;
#define EXPECT(cond)                                                          \
    do {                                                                      \
        if (cond)                                                             \
            passes++;                                                         \
        else {                                                                \
            failures++;                                                       \
            std::fprintf(stderr, "%s:%d: EXPECT(%s)\n", __FILE__, __LINE__, #cond); \
        }                                                                     \
    } while (0)

// Boundary and non-manifold edges of a surface, through VTK's own filters.
static void edges(vtkAlgorithm *surface, vtkIdType *boundary, vtkIdType *nonmanifold)
{
    vtkNew<vtkTriangleFilter> tri;
    tri->SetInputConnection(surface->GetOutputPort());
    vtkNew<vtkFeatureEdges> fe;
    fe->SetInputConnection(tri->GetOutputPort());
    fe->FeatureEdgesOff();
    fe->ManifoldEdgesOff();
    fe->NonManifoldEdgesOff();
    fe->BoundaryEdgesOn();
    fe->Update();
    *boundary = fe->GetOutput()->GetNumberOfLines();
    fe->BoundaryEdgesOff();
    fe->NonManifoldEdgesOn();
    fe->Update();
    *nonmanifold = fe->GetOutput()->GetNumberOfLines();
}

// A straight vessel: vtkLineSource -> radius array by vtkArrayCalculator -> filter.
static void straight_tube()
{
    vtkNew<vtkLineSource> line;
    line->SetPoint1(0, 0, 0);
    line->SetPoint2(0, 0, 40);
    line->SetResolution(40);
    vtkNew<vtkArrayCalculator> calc;
    calc->SetInputConnection(line->GetOutputPort());
    calc->SetAttributeTypeToPointData();
    calc->AddCoordinateScalarVariable("z", 2);
    calc->SetFunction("3 - 0.025 * z"); // 3 mm down to 2 mm
    calc->SetResultArrayName("MaximumInscribedSphereRadius");
    vtkNew<vtkTubeTreeSurfaceFilter> f;
    f->SetInputConnection(calc->GetOutputPort());
    f->SetLevel(2);
    f->CapsOn();
    f->Update();
    vtkPolyData *out = f->GetOutput();
    EXPECT(out->GetNumberOfPolys() > 0);
    EXPECT(out->GetPointData()->GetNormals() != nullptr);
    vtkIdType b = -1, nm = -1;
    edges(f, &b, &nm);
    EXPECT(b == 0);  // capped: closed
    EXPECT(nm == 0);
    // the surface is about as wide as the radii: |x| <= r + 15 %, reaching ~r
    double bounds[6];
    out->GetBounds(bounds);
    EXPECT(bounds[1] > 2.5 && bounds[1] < 3.0 * 1.15);
    EXPECT(bounds[4] < 0.5 && bounds[5] > 39.5);

    f->CapsOff();
    f->Update();
    edges(f, &b, &nm);
    EXPECT(b > 0); // open ends
    EXPECT(nm == 0);
    vtkIdType quads2 = f->GetOutput()->GetNumberOfPolys();
    f->SetLevel(3);
    f->Update();
    EXPECT(f->GetOutput()->GetNumberOfPolys() == 4 * quads2); // Catmull-Clark: x4 per level
}

// A Y: three polylines sharing the junction point (one per branch), in a
// hand-built vtkPolyData with a renamed radius array.
static void y_tree()
{
    vtkNew<vtkPoints> pts;
    vtkNew<vtkDoubleArray> rad;
    rad->SetName("Radius");
    vtkNew<vtkCellArray> lines;
    auto add_point = [&](double x, double y, double z, double r) {
        rad->InsertNextValue(r);
        return pts->InsertNextPoint(x, y, z);
    };
    vtkIdType junction = -1;
    std::vector<vtkIdType> trunk;
    for (int i = 0; i <= 30; i++)
        trunk.push_back(add_point(0, 0, i, 3.0));
    junction = trunk.back();
    lines->InsertNextCell((vtkIdType)trunk.size(), trunk.data());
    for (int side = -1; side <= 1; side += 2) {
        std::vector<vtkIdType> br(1, junction);
        for (int i = 1; i <= 20; i++)
            br.push_back(add_point(side * 0.7 * i, 0, 30 + 0.7 * i, 2.0));
        lines->InsertNextCell((vtkIdType)br.size(), br.data());
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(pts);
    pd->SetLines(lines);
    pd->GetPointData()->AddArray(rad);
    vtkNew<vtkTrivialProducer> src;
    src->SetOutput(pd);

    vtkNew<vtkTubeTreeSurfaceFilter> f;
    f->SetInputConnection(src->GetOutputPort());
    f->SetRadiusArrayName("Radius");
    f->SetLevel(2);
    f->Update();
    vtkPolyData *out = f->GetOutput();
    EXPECT(out->GetNumberOfPolys() > 0);
    EXPECT(out->GetCellData()->GetArray("SegmentId") != nullptr);
    vtkIdType b = -1, nm = -1;
    edges(f, &b, &nm);
    EXPECT(b == 0);
    EXPECT(nm == 0);
    double bounds[6];
    out->GetBounds(bounds);
    EXPECT(bounds[0] < -14 && bounds[1] > 14); // both branches are there
    EXPECT(bounds[5] > 43);

    // a missing radius array is an error, not a crash
    vtkNew<vtkCallbackCommand> quiet; // keep the expected error off stderr
    quiet->SetCallback([](vtkObject *, unsigned long, void *, void *) {});
    f->AddObserver(vtkCommand::ErrorEvent, quiet);
    f->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, quiet);
    f->SetRadiusArrayName("NoSuchArray");
    f->Update();
    EXPECT(f->GetOutput()->GetNumberOfPoints() == 0);
}

int main()
{
    straight_tube();
    y_tree();
    std::printf("%d passed, %d failed\n", passes, failures);
    return failures ? 1 : 0;
}
