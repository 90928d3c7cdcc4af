#include "SourceMeshLayer.h"

#include "VtkView.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

namespace voxtree::editor {

struct SourceMeshLayer::Impl {
    VtkView& view;
    vtkNew<vtkActor> actor;
    vtkNew<vtkPolyDataMapper> mapper;
    std::shared_ptr<const TriangleMesh> mesh;
    std::size_t triangles = 0;
    bool visible = false;

    explicit Impl(VtkView& v) : view(v) {}

    void updateVisibility() { actor->SetVisibility(visible && triangles > 0); }
};

SourceMeshLayer::SourceMeshLayer(VtkView& view) : d(std::make_unique<Impl>(view))
{
    d->mapper->ScalarVisibilityOff();
    d->actor->SetMapper(d->mapper);
    vtkProperty* p = d->actor->GetProperty();
    p->SetColor(0.30, 0.62, 1.00);
    p->SetOpacity(0.40);
    p->SetAmbient(0.30);
    p->SetDiffuse(0.70);
    p->SetSpecular(0.0);
    p->BackfaceCullingOff(); // open meshes and both sides of a shell are seen
    d->actor->PickableOff();
    d->actor->VisibilityOff();
    d->view.renderer()->AddActor(d->actor);
}

SourceMeshLayer::~SourceMeshLayer()
{
    d->view.makeRenderContextCurrent(); // release GL objects in their context
    d->view.renderer()->RemoveActor(d->actor);
}

void SourceMeshLayer::setMesh(std::shared_ptr<const TriangleMesh> mesh)
{
    d->mesh = std::move(mesh);
    d->view.makeRenderContextCurrent();
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    d->triangles = 0;
    if (d->mesh && !d->mesh->empty()) {
        const TriangleMesh::Bounds b = d->mesh->bounds();
        const glm::dvec3 anchor = 0.5 * (b.min + b.max);
        const std::vector<glm::dvec3>& v = d->mesh->vertices();
        vtkNew<vtkFloatArray> positions;
        positions->SetNumberOfComponents(3);
        positions->SetNumberOfTuples(vtkIdType(v.size()));
        float* out = positions->GetPointer(0);
        for (std::size_t i = 0; i < v.size(); ++i) {
            const glm::dvec3 r = v[i] - anchor; // small: exact enough in float
            out[3 * i] = float(r.x);
            out[3 * i + 1] = float(r.y);
            out[3 * i + 2] = float(r.z);
        }
        vtkNew<vtkPoints> points;
        points->SetData(positions);

        const std::vector<TriangleMesh::Triangle>& t = d->mesh->triangles();
        vtkNew<vtkIdTypeArray> offsets, connectivity;
        offsets->SetNumberOfTuples(vtkIdType(t.size() + 1));
        connectivity->SetNumberOfTuples(vtkIdType(3 * t.size()));
        vtkIdType* o = offsets->GetPointer(0);
        vtkIdType* c = connectivity->GetPointer(0);
        for (std::size_t i = 0; i < t.size(); ++i) {
            o[i] = vtkIdType(3 * i);
            for (int k = 0; k < 3; ++k)
                c[3 * i + k] = vtkIdType(t[i][k]);
        }
        o[t.size()] = vtkIdType(3 * t.size());
        vtkNew<vtkCellArray> cells;
        cells->SetData(offsets, connectivity);
        poly->SetPoints(points);
        poly->SetPolys(cells);
        d->actor->SetPosition(anchor.x, anchor.y, anchor.z);
        d->triangles = t.size();
    }
    d->mapper->SetInputDataObject(poly);
    d->updateVisibility();
    d->view.update();
}

bool SourceMeshLayer::hasMesh() const
{
    return d->triangles > 0;
}

void SourceMeshLayer::setVisible(bool visible)
{
    d->visible = visible;
    d->updateVisibility();
    d->view.update();
}

bool SourceMeshLayer::isVisible() const
{
    return d->visible;
}

std::size_t SourceMeshLayer::triangleCount() const
{
    return d->triangles;
}

} // namespace voxtree::editor
