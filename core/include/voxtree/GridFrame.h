#pragma once
// Places a voxel grid in the world: a voxel size in metres and the global
// index of local voxel (0, 0, 0), a whole number of voxels, so moving or
// re-creating a grid never accumulates rounding. All positions are doubles
// (metres); there are no float positions anywhere in Voxtree.
// Conversion conventions are those of voxtree/Coord.h.

#include <voxtree/Coord.h>

#include <glm/vec3.hpp>

#include <optional>

namespace voxtree {

class GridFrame {
public:
    /// Accepted voxel sizes, in metres.
    static constexpr double kMinVoxelSize = 1e-9;
    static constexpr double kMaxVoxelSize = 1e9;
    /// Largest |origin| on any axis, in voxels: leaves room for a 2^21 grid
    /// inside kMaxWorldIndex.
    static constexpr std::int64_t kMaxOrigin = kMaxWorldIndex - nodeSize(kMaxLevels);

    GridFrame() = default;
    /// @throw Error(InvalidArgument) for a voxel size outside
    /// [kMinVoxelSize, kMaxVoxelSize] (or NaN) or an origin beyond kMaxOrigin.
    GridFrame(double voxelSize, Index3 origin);
    /// The frame whose local voxel (0, 0, 0) contains `worldOrigin`, i.e. the
    /// origin snapped DOWN to the world grid of this voxel size.
    /// @throw Error(InvalidArgument) as above, or for a non-finite position.
    static GridFrame snapped(double voxelSize, glm::dvec3 worldOrigin);

    double voxelSize() const { return mVoxelSize; }
    /// Global index of local voxel (0, 0, 0).
    Index3 origin() const { return mOrigin; }
    /// World position of local voxel (0, 0, 0)'s minimum corner.
    glm::dvec3 originWorld() const { return voxelMin({0, 0, 0}); }

    /// Global index of the voxel containing world point w; nullopt when w is
    /// not finite or further than kMaxWorldIndex voxels from the world origin.
    std::optional<Index3> globalIndex(glm::dvec3 w) const;
    /// Local index (relative to origin()) of the voxel containing w; it may
    /// lie outside any particular grid's bounds.
    std::optional<Index3> localIndex(glm::dvec3 w) const;

    Index3 toGlobal(Index3 local) const { return local + mOrigin; }
    Index3 toLocal(Index3 global) const { return global - mOrigin; }

    /// World position of a local voxel's minimum corner; it maps back to
    /// that voxel.
    glm::dvec3 voxelMin(Index3 local) const;
    /// World position of a local voxel's centre.
    glm::dvec3 voxelCentre(Index3 local) const;

    /// Moves the origin by a whole number of voxels.
    /// @throw Error(OutOfRange) when the result would exceed kMaxOrigin.
    void shift(Index3 delta);

    friend bool operator==(const GridFrame&, const GridFrame&) = default;

private:
    double mVoxelSize = 1.0;
    Index3 mOrigin;
};

} // namespace voxtree
