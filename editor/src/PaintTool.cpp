#include "PaintTool.h"

#include <QCoreApplication>

namespace voxtree::editor {

QString PaintTool::name() const
{
    return QCoreApplication::translate("PaintTool", "&Paint");
}

QKeySequence PaintTool::shortcut() const
{
    return QKeySequence(Qt::Key_B);
}

QString PaintTool::statusTip() const
{
    return QCoreApplication::translate("PaintTool", "Left click on a face adds a voxel on that side; drag to paint");
}

void PaintTool::beginStroke()
{
    mPainted.clear();
}

std::vector<VoxelChange> PaintTool::step(const Document& document, const std::optional<Pick>& pick, const Brush& brush)
{
    if (!pick)
        return {};
    Index3 target = pick->voxel;
    if (!pick->onFloor) {
        if (pick->normal == glm::ivec3(0) || mPainted.contains(pick->voxel))
            return {};
        target = pick->voxel + Index3{pick->normal.x, pick->normal.y, pick->normal.z};
    }
    const Octree& tree = document.tree();
    if (!tree.inBounds(target.x, target.y, target.z))
        return {};
    std::vector<VoxelChange> changes;
    for (const Index3& v : brush.footprint(tree, target)) {
        if (tree.isSolid(v.x, v.y, v.z))
            continue;
        mPainted.insert(v);
        changes.push_back({v, true});
    }
    return changes;
}

void PaintTool::endStroke()
{
    mPainted.clear();
}

} // namespace voxtree::editor
