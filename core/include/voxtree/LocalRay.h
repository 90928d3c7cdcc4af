#pragma once
// A ray in a grid's local voxel units, prepared for exact traversal. This
// header holds the geometry every Voxtree ray traversal (and its tests)
// shares, so that they agree on every tie to the last bit.
//
// Conventions (see also voxtree/Coord.h: voxel (i, j, k) has its minimum
// corner at (i, j, k) in local units and covers [i, i + 1) per axis):
// - The ray is p(t) = origin + t * direction with a unit direction, so t is
//   the distance travelled in voxels (world distance = t * voxel size).
// - crossing(a, b) is THE time at which the ray crosses the plane
//   coordinate a == b; every traversal computes it with this one formula,
//   so equal times are equal everywhere. It is monotonic in b.
// - The ray occupies, during (t, t + e), the voxel whose index on each axis
//   is voxelAfter(a, t). A voxel is hit when the ray spends a positive time
//   inside it: a ray through an edge or a corner (two or three crossing
//   times equal) steps diagonally and does not touch the voxels that only
//   share that edge or corner with it. This is the same in every octant.
// - A direction component that is zero (or so small that its reciprocal
//   overflows) is "parallel": the ray keeps the origin's index floor(o) on
//   that axis, so a ray lying in a voxel face plane belongs to the voxels on
//   the + side of the plane, as points do in Coord.h.
// - A ray starting exactly on a face plane (with a nonzero component across
//   it) starts in the voxel it moves into.

#include <voxtree/GridFrame.h>

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>

namespace voxtree {

class LocalRay {
public:
    /// Farthest supported origin from the local origin, in voxels per axis:
    /// below it distinct integer planes have distinct crossing times.
    static constexpr double kMaxOrigin = double(std::int64_t{1} << 46);

    /// A ray in local voxel units; the direction need not be normalised.
    /// @throw Error(InvalidArgument) when the direction is zero or not finite,
    /// or the origin not finite; Error(OutOfRange) when |origin| exceeds
    /// kMaxOrigin on an axis.
    LocalRay(glm::dvec3 origin, glm::dvec3 direction);

    /// The world ray (metres) in the local units of `frame`. The origin is
    /// converted with Coord.h's rule: within 4 ulps of a voxel boundary it is
    /// exactly on it.
    /// @throw Error as the constructor does.
    static LocalRay fromWorld(const GridFrame& frame, glm::dvec3 origin, glm::dvec3 direction);

    const glm::dvec3& origin() const { return mOrigin; }
    /// Unit length; parallel components are exactly 0.
    const glm::dvec3& direction() const { return mDirection; }
    bool parallel(int axis) const { return mInverse[std::size_t(axis)] == 0.0; }
    /// -1, 0 (parallel) or +1.
    int step(int axis) const { return mStep[std::size_t(axis)]; }
    /// 1 / direction[axis], or 0 for a parallel axis.
    double inverse(int axis) const { return mInverse[std::size_t(axis)]; }

    /// Time at which the ray crosses the plane `coordinate[axis] == b`.
    /// @note Not meaningful for a parallel axis (returns +-0).
    double crossing(int axis, std::int64_t b) const
    {
        return (double(b) - mOrigin[axis]) * mInverse[std::size_t(axis)];
    }

    /// Index, on `axis`, of the voxel the ray occupies just after time t,
    /// searched in [lo, hi] (the caller knows it lies there; the result is
    /// clamped to it otherwise). For a parallel axis: floor(origin).
    std::int64_t voxelAfter(int axis, double t, std::int64_t lo, std::int64_t hi) const;

    /// Time at which the ray enters voxel index v on a non-parallel axis
    /// (its near plane): crossing(axis, v) moving up, crossing(axis, v + 1)
    /// moving down.
    double entryTime(int axis, std::int64_t v) const
    {
        return crossing(axis, mStep[std::size_t(axis)] > 0 ? v : v + 1);
    }
    /// Time at which it leaves voxel index v on a non-parallel axis.
    double exitTime(int axis, std::int64_t v) const { return crossing(axis, mStep[std::size_t(axis)] > 0 ? v + 1 : v); }

    glm::dvec3 at(double t) const { return mOrigin + t * mDirection; }

private:
    glm::dvec3 mOrigin{0.0};
    glm::dvec3 mDirection{1.0, 0.0, 0.0};
    std::array<double, 3> mInverse{1.0, 0.0, 0.0};
    std::array<int, 3> mStep{1, 0, 0};
};

} // namespace voxtree
