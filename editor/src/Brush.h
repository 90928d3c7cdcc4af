#pragma once
// The brush both tools use: which voxels one stroke step touches around the
// voxel it is centred on. Radius 0 is the single voxel; radius r covers the
// voxels whose offset d from the centre satisfies max(|dx|, |dy|, |dz|) <= r
// (Cube: (2r + 1)^3 voxels) or dx^2 + dy^2 + dz^2 <= r^2 + r (Sphere: the
// voxels whose centres lie within about r + 1/2 of the centre's, since
// (r + 1/2)^2 rounds down to r^2 + r for integer offsets; radius 1 is the
// 3^3 cube less its corners, and every radius has the cube's symmetries).
//
// The footprint is clipped to the tree's bounds and listed in a fixed order
// (z, then y, then x), so a stroke's changes and its undo are reproducible.

#include <voxtree/Octree.h>

#include <QString>

#include <vector>

namespace voxtree::editor {

enum class BrushShape { Cube, Sphere };

struct Brush {
    /// Largest radius offered: (2 * 32 + 1)^3 = 274,625 voxels per step.
    static constexpr int kMaxRadius = 32;

    int radius = 0; ///< in voxels, 0..kMaxRadius
    BrushShape shape = BrushShape::Cube;

    /// True when offset d (from the centre) is inside the brush.
    bool covers(Index3 d) const;
    /// The voxels of the brush centred on `centre` that lie inside `tree`.
    std::vector<Index3> footprint(const Octree& tree, Index3 centre) const;

    static QString shapeName(BrushShape shape);
    friend bool operator==(const Brush&, const Brush&) = default;
};

} // namespace voxtree::editor
