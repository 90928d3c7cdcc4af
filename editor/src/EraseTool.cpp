#include "EraseTool.h"

#include <QCoreApplication>

namespace voxtree::editor {

QString EraseTool::name() const
{
    return QCoreApplication::translate("EraseTool", "&Erase");
}

QKeySequence EraseTool::shortcut() const
{
    return QKeySequence(Qt::Key_E);
}

QString EraseTool::statusTip() const
{
    return QCoreApplication::translate("EraseTool", "Left click removes the voxel under the cursor; drag to erase");
}

std::vector<VoxelChange> EraseTool::step(const Document& document, const std::optional<Pick>& pick, const Brush& brush)
{
    if (!pick || pick->onFloor)
        return {};
    const Octree& tree = document.tree();
    std::vector<VoxelChange> changes;
    for (const Index3& v : brush.footprint(tree, pick->voxel))
        if (tree.isSolid(v.x, v.y, v.z))
            changes.push_back({v, false});
    return changes;
}

} // namespace voxtree::editor
