#pragma once
// Erase: a click removes the brush centred on the voxel under the cursor; a
// drag removes every voxel it passes over (digging in, as each removal
// exposes the next).

#include "Tool.h"

namespace voxtree::editor {

class EraseTool : public Tool {
public:
    QString name() const override;
    QKeySequence shortcut() const override;
    QString statusTip() const override;
    std::vector<VoxelChange> step(const Document& document, const std::optional<Pick>& pick,
                                  const Brush& brush) override;
};

} // namespace voxtree::editor
