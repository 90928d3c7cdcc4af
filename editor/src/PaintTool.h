#pragma once
// Paint: a click on a voxel face adds the brush centred on the voxel on that
// face's side (on the floor: the voxel there). While dragging, faces of
// voxels this stroke added are skipped, so a drag paints one layer over the
// surface instead of growing a column towards the camera.

#include "Tool.h"

#include <set>

namespace voxtree::editor {

class PaintTool : public Tool {
public:
    QString name() const override;
    QKeySequence shortcut() const override;
    QString statusTip() const override;
    void beginStroke() override;
    std::vector<VoxelChange> step(const Document& document, const std::optional<Pick>& pick,
                                  const Brush& brush) override;
    void endStroke() override;

private:
    std::set<Index3> mPainted; ///< voxels added during the current stroke
};

} // namespace voxtree::editor
