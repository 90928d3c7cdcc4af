#pragma once
// The level overlay: the boxes of the octree's nodes at chosen levels
// (Octree::forEachNode), drawn as wireframes over the voxels in a VtkView.
//
// One VTK actor and one polydata per shown level (8 points and 12 lines per
// node), never an actor per node. Vertices are the nodes' corners in the
// grid's local voxel units, integers below 2^21 and so exact in float; the
// actor is placed at GridFrame::originWorld() and scaled by the voxel size,
// both in double, so the boxes sit exactly on the voxel grid however far
// from the world origin it is.
//
// Look: a fixed palette by level (style()); finer levels are thinner and
// more transparent, so several levels shown at once stay readable.
// Limit: a level with more than kMaxBoxes nodes is refused (show() returns
// false and draws nothing) rather than freezing the window.
//
// VTK stays in LevelOverlay.cpp.

#include <voxtree/VoxelGrid.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace voxtree::editor {

class VtkView;

class LevelOverlay {
public:
    static constexpr std::uint64_t kMaxBoxes = 250'000;

    struct Style {
        std::array<double, 3> rgb; ///< in [0, 1]
        double opacity = 1.0;
        double lineWidth = 1.0; ///< pixels
    };
    /// The look of `level`'s boxes: colour from a fixed palette of 8 (level
    /// modulo 8), width and opacity growing with the level up to level 5.
    static Style style(int level);

    explicit LevelOverlay(VtkView& view);
    ~LevelOverlay();
    LevelOverlay(const LevelOverlay&) = delete;
    LevelOverlay& operator=(const LevelOverlay&) = delete;

    /// Builds and shows the boxes of `level` of `grid` (rebuilt when shown
    /// already). False, and the level hidden, when the level is not one of
    /// the grid's (0..levels()) or has more than kMaxBoxes nodes.
    bool show(const VoxelGrid& grid, int level);
    void hide(int level);
    void hideAll();
    bool isShown(int level) const;
    /// Shown levels, ascending.
    std::vector<int> shownLevels() const;
    /// Boxes drawn for `level` (0 when hidden).
    std::uint64_t boxCount(int level) const;

    /// Rebuilds every shown level from `grid` (after edits or a new
    /// document). Levels it can no longer show (beyond the grid's levels,
    /// or over kMaxBoxes) are hidden and returned.
    std::vector<int> refresh(const VoxelGrid& grid);

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace voxtree::editor
