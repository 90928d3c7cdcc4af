#include "ToolController.h"

#include "StrokeCommand.h"
#include "VtkView.h"

#include <QUndoStack>

#include <algorithm>
#include <cmath>

namespace voxtree::editor {

ToolController::ToolController(Document& document, QUndoStack& undoStack, VtkView& view, QObject* parent)
    : QObject(parent), mDocument(document), mUndoStack(undoStack), mView(view)
{
    connect(&view, &VtkView::toolPressed, this, [this](QPointF pos) { press(pos); });
    connect(&view, &VtkView::toolDragged, this, [this](QPointF pos) { drag(pos); });
    connect(&view, &VtkView::toolReleased, this, [this](QPointF) { release(); });
    connect(&document, &Document::replaced, this, [this] { release(); });
}

void ToolController::setTool(Tool* tool)
{
    release();
    mTool = tool;
}

void ToolController::setBrush(Brush brush)
{
    brush.radius = std::clamp(brush.radius, 0, Brush::kMaxRadius);
    if (brush == mBrush)
        return;
    mBrush = brush;
    emit brushChanged(mBrush);
}

std::optional<Pick> ToolController::pickAt(QPointF pos) const
{
    const WorldRay ray = mView.rayAt(pos);
    if (const auto hit = mDocument.pick(ray.origin, ray.direction))
        return Pick{hit->voxel, hit->normal, false, hit->point};

    // Nothing solid on the ray: the floor of the grid, seen from above.
    const GridFrame& frame = mDocument.grid().frame();
    const double floorY = frame.originWorld().y;
    if (!(ray.direction.y < 0.0) || !(ray.origin.y > floorY))
        return std::nullopt;
    const double t = (floorY - ray.origin.y) / ray.direction.y;
    const glm::dvec3 p = ray.origin + t * ray.direction;
    const auto local = frame.localIndex(p);
    if (!local)
        return std::nullopt;
    const Index3 voxel{local->x, 0, local->z};
    if (!mDocument.tree().inBounds(voxel.x, voxel.y, voxel.z))
        return std::nullopt;
    return Pick{voxel, {0, 1, 0}, true, {p.x, floorY, p.z}};
}

void ToolController::setEnabled(bool enabled)
{
    if (!enabled)
        release();
    mEnabled = enabled;
}

void ToolController::press(QPointF pos)
{
    if (!mTool || !mEnabled)
        return;
    release();
    mStrokeActive = true;
    ++mStroke;
    mTool->beginStroke();
    stepAt(pos);
}

void ToolController::drag(QPointF pos)
{
    if (mStrokeActive)
        stepAt(pos);
}

void ToolController::release()
{
    if (!mStrokeActive)
        return;
    mStrokeActive = false;
    if (mTool)
        mTool->endStroke();
}

void ToolController::stepAt(QPointF pos)
{
    std::vector<VoxelChange> changes = mTool->step(mDocument, pickAt(pos), mBrush);
    const Octree& tree = mDocument.tree();
    std::erase_if(changes, [&](const VoxelChange& c) {
        return !tree.inBounds(c.voxel.x, c.voxel.y, c.voxel.z) ||
               tree.isSolid(c.voxel.x, c.voxel.y, c.voxel.z) == c.solid;
    });
    if (changes.empty())
        return;
    QString text = mTool->name();
    text.remove(QLatin1Char('&'));
    mUndoStack.push(new StrokeCommand(mDocument, std::move(changes), mStroke, text));
}

} // namespace voxtree::editor
