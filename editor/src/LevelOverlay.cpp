#include "LevelOverlay.h"

#include "VtkView.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt32Array.h>

#include <algorithm>
#include <map>

namespace voxtree::editor {

namespace {

/// Corner c of a box: bit 0 -> max x, bit 1 -> max y, bit 2 -> max z.
constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                               {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

vtkSmartPointer<vtkPolyData> boxesOf(const Octree& tree, int level, std::uint64_t count)
{
    vtkNew<vtkFloatArray> positions;
    positions->SetNumberOfComponents(3);
    positions->SetNumberOfTuples(vtkIdType(8 * count));
    vtkNew<vtkTypeInt32Array> offsets, connectivity;
    offsets->SetNumberOfTuples(vtkIdType(12 * count + 1));
    connectivity->SetNumberOfTuples(vtkIdType(24 * count));
    float* p = positions->GetPointer(0);
    std::int32_t* o = offsets->GetPointer(0);
    std::int32_t* c = connectivity->GetPointer(0);
    std::int32_t box = 0;
    tree.forEachNode(level, [&](const Octree::Node& n) {
        const float lo[3] = {float(n.bounds.min.x), float(n.bounds.min.y), float(n.bounds.min.z)};
        const float hi[3] = {float(n.bounds.max.x + 1), float(n.bounds.max.y + 1), float(n.bounds.max.z + 1)};
        for (int k = 0; k < 8; ++k) {
            *p++ = (k & 1) ? hi[0] : lo[0];
            *p++ = (k & 2) ? hi[1] : lo[1];
            *p++ = (k & 4) ? hi[2] : lo[2];
        }
        for (const auto& e : kEdges) {
            *c++ = 8 * box + e[0];
            *c++ = 8 * box + e[1];
        }
        ++box;
    });
    for (std::int32_t i = 0; i <= std::int32_t(12 * count); ++i)
        o[i] = 2 * i;
    vtkNew<vtkPoints> points;
    points->SetData(positions);
    vtkNew<vtkCellArray> lines;
    lines->SetData(offsets, connectivity);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(lines);
    return poly;
}

} // namespace

LevelOverlay::Style LevelOverlay::style(int level)
{
    // A qualitative palette readable on the view's dark grey background.
    static constexpr std::array<std::array<double, 3>, 8> kPalette = {{
        {1.00, 0.85, 0.25}, // 0 yellow
        {0.40, 0.85, 1.00}, // 1 sky blue
        {1.00, 0.45, 0.35}, // 2 coral
        {0.45, 0.95, 0.45}, // 3 green
        {0.85, 0.50, 1.00}, // 4 violet
        {1.00, 0.65, 0.15}, // 5 orange
        {0.30, 0.65, 1.00}, // 6 blue
        {1.00, 0.45, 0.80}, // 7 pink
    }};
    const int clamped = std::clamp(level, 0, 5);
    Style s;
    s.rgb = kPalette[std::size_t(std::max(level, 0) % 8)];
    s.opacity = 0.4 + 0.12 * clamped;  // 0.4 for voxels .. 1.0 from level 5
    s.lineWidth = 1.0 + 0.4 * clamped; // 1 px .. 3 px
    return s;
}

struct LevelOverlay::Impl {
    struct Shown {
        vtkSmartPointer<vtkActor> actor;
        std::uint64_t boxes = 0;
    };
    VtkView& view;
    vtkRenderer* renderer;
    std::map<int, Shown> levels;

    explicit Impl(VtkView& v) : view(v), renderer(v.renderer()) {}

    void remove(std::map<int, Shown>::iterator it)
    {
        view.makeRenderContextCurrent(); // the actor's GL objects go with it
        renderer->RemoveActor(it->second.actor);
        levels.erase(it);
    }
};

LevelOverlay::LevelOverlay(VtkView& view) : d(std::make_unique<Impl>(view)) {}

LevelOverlay::~LevelOverlay()
{
    hideAll();
}

bool LevelOverlay::show(const VoxelGrid& grid, int level)
{
    const Octree& tree = grid.tree();
    if (level < 0 || level > tree.levels()) {
        hide(level);
        return false;
    }
    const std::uint64_t count = tree.nodesPerLevel()[std::size_t(level)];
    if (count > kMaxBoxes) {
        hide(level);
        return false;
    }
    auto it = d->levels.find(level);
    if (it == d->levels.end()) {
        Impl::Shown s;
        s.actor = vtkSmartPointer<vtkActor>::New();
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->ScalarVisibilityOff();
        s.actor->SetMapper(mapper);
        const Style st = style(level);
        vtkProperty* p = s.actor->GetProperty();
        p->SetColor(st.rgb[0], st.rgb[1], st.rgb[2]);
        p->SetOpacity(st.opacity);
        p->SetLineWidth(float(st.lineWidth));
        p->LightingOff(); // flat colour whatever the line's direction
        s.actor->PickableOff();
        d->renderer->AddActor(s.actor);
        it = d->levels.emplace(level, s).first;
    }
    const double size = grid.frame().voxelSize();
    const glm::dvec3 origin = grid.frame().originWorld();
    it->second.actor->SetPosition(origin.x, origin.y, origin.z);
    it->second.actor->SetScale(size, size, size);
    it->second.actor->GetMapper()->SetInputDataObject(boxesOf(tree, level, count));
    it->second.boxes = count;
    d->view.update();
    return true;
}

void LevelOverlay::hide(int level)
{
    auto it = d->levels.find(level);
    if (it == d->levels.end())
        return;
    d->remove(it);
    d->view.update();
}

void LevelOverlay::hideAll()
{
    while (!d->levels.empty())
        d->remove(d->levels.begin());
    d->view.update();
}

bool LevelOverlay::isShown(int level) const
{
    return d->levels.count(level) != 0;
}

std::vector<int> LevelOverlay::shownLevels() const
{
    std::vector<int> out;
    for (const auto& [level, s] : d->levels)
        out.push_back(level);
    return out;
}

std::uint64_t LevelOverlay::boxCount(int level) const
{
    auto it = d->levels.find(level);
    return it == d->levels.end() ? 0 : it->second.boxes;
}

std::vector<int> LevelOverlay::refresh(const VoxelGrid& grid)
{
    std::vector<int> dropped;
    for (int level : shownLevels())
        if (!show(grid, level))
            dropped.push_back(level);
    return dropped;
}

} // namespace voxtree::editor
