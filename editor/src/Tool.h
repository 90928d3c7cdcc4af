#pragma once
// The tool interface: what a left-button stroke in the view does to the
// voxels. One file per tool (PaintTool, EraseTool), all registered in one
// place (Tools.cpp). A tool decides WHICH voxels a stroke step changes; the
// ToolController does the picking and turns each step into a StrokeCommand
// on the undo stack, so one stroke is one undo step.
//
// Tools get the document as a parameter and keep no other scene state.

#include "Brush.h"
#include "Document.h"

#include <QKeySequence>
#include <QString>

#include <glm/vec3.hpp>

#include <optional>
#include <vector>

namespace voxtree::editor {

/// What the cursor is on: a solid voxel's face, or, where the ray meets no
/// voxel, the grid's floor (the plane local y = 0 seen from above), so that
/// an empty scene can be painted on.
struct Pick {
    Index3 voxel;         ///< the solid voxel hit; on the floor, the empty voxel at y = 0 there
    glm::ivec3 normal{0}; ///< outward normal of the face entered; (0, 1, 0) on the floor
    bool onFloor = false;
    glm::dvec3 point{0.0}; ///< world position where the ray entered the voxel (or met the floor)
};

class Tool {
public:
    virtual ~Tool() = default;
    /// Menu and toolbar text.
    virtual QString name() const = 0;
    virtual QKeySequence shortcut() const = 0;
    virtual QString statusTip() const = 0;

    /// A new stroke starts (left button pressed).
    virtual void beginStroke() {}
    /// The voxel changes of one step of the stroke (the press, then each
    /// drag event) with the cursor on `pick` (nullopt: on nothing), using
    /// `brush` around the voxel the tool acts on. Changes that would not
    /// change a voxel are dropped by the caller.
    virtual std::vector<VoxelChange> step(const Document& document, const std::optional<Pick>& pick,
                                          const Brush& brush) = 0;
    /// The stroke ended (left button released).
    virtual void endStroke() {}
};

} // namespace voxtree::editor
