#pragma once
// An octree placed in the world by a GridFrame: the scene's voxels. The
// window it spans can follow a moving camera (recentre) while every voxel
// keeps its exact world position.

#include <voxtree/GridFrame.h>
#include <voxtree/Octree.h>

#include <vector>

namespace voxtree {

class VoxelGrid {
public:
    /// @throw Error as Octree(levels) does.
    VoxelGrid(int levels, GridFrame frame);

    Octree& tree() { return mTree; }
    const Octree& tree() const { return mTree; }
    const GridFrame& frame() const { return mFrame; }
    int levels() const { return mTree.levels(); }

    /// Local index of the voxel containing world point w, or nullopt when w
    /// is outside the grid (or not finite).
    std::optional<Index3> voxelAt(glm::dvec3 w) const;

    /// Moves the window so that the voxel containing `worldPosition` is as
    /// close to the grid's centre as a whole number of `snapStep` voxels
    /// allows (the origin stays a multiple of snapStep). Voxels that stay
    /// inside keep their world position; those that leave are dropped.
    /// Returns the newly exposed region as disjoint boxes in the NEW local
    /// indices (empty when the window did not move).
    /// @throw Error(InvalidArgument) for snapStep < 1 or a non-finite or
    /// unreachable position; the grid is unchanged then.
    std::vector<Box> recentre(glm::dvec3 worldPosition, std::int64_t snapStep);
    /// Moves the window by `delta` voxels (new origin = old origin + delta);
    /// returns the exposed boxes as recentre() does.
    std::vector<Box> shiftWindow(Index3 delta);

    friend bool operator==(const VoxelGrid&, const VoxelGrid&) = default;

private:
    GridFrame mFrame;
    Octree mTree;
};

} // namespace voxtree
