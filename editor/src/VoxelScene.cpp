#include "VoxelScene.h"

#include "ChunkMesher.h"
#include "VtkView.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLightKit.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOutlineSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cstring>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace voxtree::editor {

namespace {

constexpr double kVoxelColour[3] = {0.86, 0.80, 0.68};
/// A face of AO value a is drawn in kVoxelColour * (kDarkest + (1 - kDarkest) a).
constexpr double kDarkest = 0.2;
constexpr char kShadeArray[] = "AO";

/// Chunk coordinates are below 2^(kMaxLevels - kChunkLevel) = 2^16: 21 bits each is plenty.
std::uint64_t chunkKey(Index3 c)
{
    return std::uint64_t(c.x) | (std::uint64_t(c.y) << 21) | (std::uint64_t(c.z) << 42);
}

Index3 chunkFromKey(std::uint64_t k)
{
    constexpr std::uint64_t m = (std::uint64_t{1} << 21) - 1;
    return {std::int64_t(k & m), std::int64_t((k >> 21) & m), std::int64_t((k >> 42) & m)};
}

vtkSmartPointer<vtkPolyData> toPolyData(const ChunkMesh& mesh)
{
    const vtkIdType corners = vtkIdType(mesh.points.size() / 3);
    const vtkIdType cells = vtkIdType(mesh.cellCount());

    vtkNew<vtkFloatArray> positions;
    positions->SetNumberOfComponents(3);
    positions->SetNumberOfTuples(corners);
    std::memcpy(positions->GetPointer(0), mesh.points.data(), mesh.points.size() * sizeof(float));
    vtkNew<vtkPoints> points;
    points->SetData(positions);

    vtkNew<vtkFloatArray> normals;
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(corners);
    std::memcpy(normals->GetPointer(0), mesh.normals.data(), mesh.normals.size() * sizeof(float));

    vtkNew<vtkIdTypeArray> offsets, connectivity;
    offsets->SetNumberOfTuples(cells + 1);
    connectivity->SetNumberOfTuples(vtkIdType(mesh.cells.size()));
    vtkIdType* o = offsets->GetPointer(0);
    for (vtkIdType f = 0; f <= cells; ++f)
        o[f] = mesh.cornersPerCell * f;
    std::copy(mesh.cells.begin(), mesh.cells.end(), connectivity->GetPointer(0));
    vtkNew<vtkCellArray> polys;
    polys->SetData(offsets, connectivity);

    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->GetPointData()->SetNormals(normals);
    poly->SetPolys(polys);
    if (!mesh.shades.empty()) {
        vtkNew<vtkFloatArray> shades;
        shades->SetName(kShadeArray);
        shades->SetNumberOfTuples(cells);
        std::memcpy(shades->GetPointer(0), mesh.shades.data(), mesh.shades.size() * sizeof(float));
        poly->GetCellData()->SetScalars(shades);
    }
    return poly;
}

} // namespace

struct VoxelScene::Impl {
    struct Chunk {
        vtkSmartPointer<vtkActor> actor;
        std::uint64_t faces = 0;
        std::uint64_t triangles = 0;
        bool shaded = false;
    };

    VtkView& view;
    vtkRenderer* renderer;
    std::unordered_map<std::uint64_t, Chunk> chunks;
    vtkNew<vtkOutlineSource> outline;
    vtkNew<vtkActor> outlineActor;
    vtkNew<vtkProperty> voxelProperty; ///< shared by every chunk actor
    vtkNew<vtkLookupTable> shadeTable; ///< AO value -> colour, shared by every shaded chunk
    std::uint64_t faces = 0;
    std::uint64_t triangles = 0;
    std::size_t lastRebuilt = 0;

    explicit Impl(VtkView& v) : view(v), renderer(v.renderer()) {}

    void rebuildChunk(const VoxelGrid& grid, Octree::Cursor& cursor, Index3 chunk, const AmbientOcclusion* ao)
    {
        const ChunkMesh mesh = ChunkMesher::build(grid.tree(), cursor, chunk, ao);
        const std::uint64_t key = chunkKey(chunk);
        auto it = chunks.find(key);
        if (mesh.empty()) {
            if (it != chunks.end()) {
                faces -= it->second.faces;
                triangles -= it->second.triangles;
                renderer->RemoveActor(it->second.actor);
                chunks.erase(it);
            }
            return;
        }
        if (it == chunks.end()) {
            Chunk c;
            c.actor = vtkSmartPointer<vtkActor>::New();
            vtkNew<vtkPolyDataMapper> mapper;
            mapper->ScalarVisibilityOff();
            c.actor->SetMapper(mapper);
            c.actor->SetProperty(voxelProperty);
            const double s = grid.frame().voxelSize();
            const glm::dvec3 p = grid.frame().voxelMin(ChunkMesher::chunkOrigin(chunk));
            c.actor->SetPosition(p.x, p.y, p.z);
            c.actor->SetScale(s, s, s);
            renderer->AddActor(c.actor);
            it = chunks.emplace(key, c).first;
        }
        vtkMapper* mapper = it->second.actor->GetMapper();
        mapper->SetInputDataObject(toPolyData(mesh));
        const bool shaded = !mesh.shades.empty();
        if (shaded) {
            mapper->SetLookupTable(shadeTable);
            mapper->SetScalarRange(0.0, 1.0);
            mapper->SetScalarModeToUseCellData();
            mapper->SetColorModeToMapScalars();
        }
        mapper->SetScalarVisibility(shaded);
        it->second.shaded = shaded;
        faces = faces - it->second.faces + mesh.faceCount();
        it->second.faces = mesh.faceCount();
        triangles = triangles - it->second.triangles + mesh.triangleCount();
        it->second.triangles = mesh.triangleCount();
    }

    void clear()
    {
        view.makeRenderContextCurrent();
        for (auto& [key, c] : chunks)
            renderer->RemoveActor(c.actor);
        chunks.clear();
        faces = 0;
        triangles = 0;
    }
};

VoxelScene::VoxelScene(VtkView& view) : d(std::make_unique<Impl>(view))
{
    vtkProperty* p = d->voxelProperty;
    p->SetColor(kVoxelColour[0], kVoxelColour[1], kVoxelColour[2]);
    p->SetAmbient(0.25);
    p->SetDiffuse(0.75);
    p->SetSpecular(0.0);
    p->SetInterpolationToFlat();
    p->BackfaceCullingOn(); // only outward faces exist: the inside of a solid is never seen

    constexpr int kShades = 256;
    d->shadeTable->SetNumberOfTableValues(kShades);
    d->shadeTable->SetTableRange(0.0, 1.0);
    for (int i = 0; i < kShades; ++i) {
        const double f = kDarkest + (1.0 - kDarkest) * double(i) / (kShades - 1);
        d->shadeTable->SetTableValue(i, kVoxelColour[0] * f, kVoxelColour[1] * f, kVoxelColour[2] * f, 1.0);
    }
    d->shadeTable->Build();

    vtkNew<vtkPolyDataMapper> outlineMapper;
    outlineMapper->SetInputConnection(d->outline->GetOutputPort());
    d->outlineActor->SetMapper(outlineMapper);
    d->outlineActor->GetProperty()->SetColor(0.55, 0.60, 0.68);
    d->outlineActor->PickableOff();
    d->renderer->AddActor(d->outlineActor);

    vtkNew<vtkLightKit> lights;
    lights->AddLightsToRenderer(d->renderer);
}

VoxelScene::~VoxelScene()
{
    d->clear();
    d->renderer->RemoveActor(d->outlineActor);
}

void VoxelScene::rebuildAll(const VoxelGrid& grid, const AmbientOcclusion* ao)
{
    d->clear();
    const glm::dvec3 lo = grid.frame().voxelMin({0, 0, 0});
    const std::int64_t n = grid.tree().size();
    const glm::dvec3 hi = grid.frame().voxelMin({n, n, n});
    d->outline->SetBounds(lo.x, hi.x, lo.y, hi.y, lo.z, hi.z);

    std::vector<Index3> toBuild;
    if (grid.levels() <= ChunkMesher::kChunkLevel) {
        if (!grid.tree().empty())
            toBuild.push_back({0, 0, 0});
    } else {
        grid.tree().forEachNode(ChunkMesher::kChunkLevel, [&](const Octree::Node& node) {
            toBuild.push_back(ChunkMesher::chunkOf(node.bounds.min));
        });
    }
    Octree::Cursor cursor;
    for (const Index3& c : toBuild)
        d->rebuildChunk(grid, cursor, c, ao);
    d->lastRebuilt = toBuild.size();
    d->view.update();
}

void VoxelScene::update(const VoxelGrid& grid, std::span<const Index3> changed, const AmbientOcclusion* ao)
{
    std::unordered_set<std::uint64_t> keys;
    for (const Index3& v : changed)
        for (const Index3& c : ChunkMesher::affectedChunks(grid.tree(), v))
            keys.insert(chunkKey(c));
    std::vector<std::uint64_t> sorted(keys.begin(), keys.end());
    std::sort(sorted.begin(), sorted.end());
    d->view.makeRenderContextCurrent(); // a chunk that became empty drops its actor
    Octree::Cursor cursor;
    for (std::uint64_t k : sorted)
        d->rebuildChunk(grid, cursor, chunkFromKey(k), ao);
    d->lastRebuilt = sorted.size();
    d->view.update();
}

void VoxelScene::updateNear(const VoxelGrid& grid, std::span<const Box> boxes, std::int64_t radius,
                            const AmbientOcclusion* ao)
{
    d->view.makeRenderContextCurrent();
    Octree::Cursor cursor;
    std::size_t rebuilt = 0;
    for (const Index3& c : ChunkMesher::chunksNear(grid.tree(), boxes, radius))
        if (d->chunks.count(chunkKey(c))) { // an empty chunk stays empty: only its faces' shades change
            d->rebuildChunk(grid, cursor, c, ao);
            ++rebuilt;
        }
    d->lastRebuilt = rebuilt;
    d->view.update();
}

std::vector<AmbientOcclusion::Face> VoxelScene::shownShades() const
{
    std::vector<AmbientOcclusion::Face> out;
    for (const auto& [key, c] : d->chunks) {
        if (!c.shaded)
            continue;
        vtkPolyData* poly = vtkPolyData::SafeDownCast(c.actor->GetMapper()->GetInputDataObject(0, 0));
        vtkFloatArray* shades = vtkFloatArray::SafeDownCast(poly->GetCellData()->GetArray(kShadeArray));
        vtkDataArray* normals = poly->GetPointData()->GetNormals();
        const Index3 origin = ChunkMesher::chunkOrigin(chunkFromKey(key));
        for (vtkIdType f = 0; f < poly->GetNumberOfPolys(); ++f) {
            // Corner 0 of a face is the voxel's min corner, moved by one along a positive normal.
            double p[3], n[3];
            poly->GetPoint(4 * f, p);
            normals->GetTuple(4 * f, n);
            const Index3 v =
                origin + Index3{std::int64_t(p[0] - std::max(n[0], 0.0)), std::int64_t(p[1] - std::max(n[1], 0.0)),
                                std::int64_t(p[2] - std::max(n[2], 0.0))};
            const int axis = n[0] != 0.0 ? 0 : n[1] != 0.0 ? 1 : 2;
            const std::uint8_t face = std::uint8_t(2 * axis + (n[axis] < 0.0 ? 1 : 0));
            out.push_back(
                {mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)), face, shades->GetValue(f)});
        }
    }
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return std::tie(a.key, a.face) < std::tie(b.key, b.face); });
    return out;
}

bool VoxelScene::shaded() const
{
    return std::any_of(d->chunks.begin(), d->chunks.end(), [](const auto& kv) { return kv.second.shaded; });
}

std::size_t VoxelScene::chunkCount() const
{
    return d->chunks.size();
}

std::uint64_t VoxelScene::faceCount() const
{
    return d->faces;
}

std::uint64_t VoxelScene::triangleCount() const
{
    return d->triangles;
}

std::size_t VoxelScene::lastRebuiltChunks() const
{
    return d->lastRebuilt;
}

} // namespace voxtree::editor
