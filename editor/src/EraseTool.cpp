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

std::vector<VoxelChange> EraseTool::step(const Document&, const std::optional<Pick>& pick)
{
    if (!pick || pick->onFloor)
        return {};
    return {{pick->voxel, false}};
}

} // namespace voxtree::editor
