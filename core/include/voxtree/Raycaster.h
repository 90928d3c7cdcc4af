#pragma once
// Ray casting into an octree: the first solid voxel a ray hits, the face it
// enters through, the distance and the entry point.
//
// The traversal is an exact 3D DDA (Amanatides and Woo) that skips every
// empty node whole, at whatever level the octree stores it: a ray through
// empty space costs one step per empty node crossed, not one per voxel.
// Exact means: the voxels visited, their order and every tie are those of
// the geometry in voxtree/LocalRay.h (the ray hits a voxel when it spends a
// positive time inside it; through an edge or a corner it steps diagonally;
// a parallel ray lying in a face plane belongs to the + side), computed with
// LocalRay::crossing() only, so a brute-force test of every voxel's box
// with the same formula gives the same voxel, face and distance bit for bit.
//
// Defined results:
// - origin inside a solid voxel (or on its boundary, moving into it):
//   a hit at distance 0 with normal (0, 0, 0) and point = origin;
// - otherwise the normal is the outward normal of the face entered, one
//   nonzero component: at an edge or a corner (several axes cross at the
//   same time) the axis with the smallest index (x, then y, then z), in every
//   octant;
// - origin outside the grid: the ray is clipped to it and may enter it;
//   a ray that misses the grid, leaves it, or reaches maxDistance first
//   returns no hit; a voxel entered exactly at maxDistance is a hit;
// - a zero-length, infinite or NaN direction, a NaN or infinite origin and
//   a negative or NaN maxDistance are Error(InvalidArgument), an origin
//   more than LocalRay::kMaxOrigin (2^46) voxels from the grid is
//   Error(OutOfRange): never a hang.
// - world <-> local conversion follows voxtree/Coord.h (an origin within 4
//   ulps of a voxel boundary is on it), so the voxel a ray starts in is the
//   one GridFrame::localIndex() names, unless the origin is on a face and the
//   ray leaves through it; the world entry point lies exactly on the entered
//   face's plane.
// Cost: O(nodes crossed). On a snapshot the DDA walks its 64-tree ray
// index (OctreeSnapshot::WideNode): it keeps the current cell, its exit
// times and its coordinates in the node at every level of the path, so a
// step is a comparison of three times, one crossing and a bit test, and
// entering a node 3 crossings per axis, one on the axis it is entered
// through, and only that one when the step went along one axis (the node
// after the one the ray left: the other axes' cells and times carry over);
// a ray that starts in the grid sets up its path from the start voxel's
// index, and one whose whole segment [0, maxT] lies in a node (2 voxels
// inside the grid) keeps no exit times above it. Before any of that, a
// finite segment's surroundings (the voxels within 2 of it on each axis: a
// box that holds every voxel the walk could hit before maxT, clipped to the
// grid when it reaches outside, then only for segments of at most
// 2^(coarse level + 1) - 6 voxels) are looked up in the snapshot's coarse occupancy map
// (OctreeSnapshot::coarseRows()) and, if that cannot rule them out, its
// fine one (fineRows(), on big sparse snapshots): nothing solid there is a
// miss with no walk at all (castLocalBesideSolid skips that test). A walk
// from the root (a ray the walk clips to the grid: infinite, reaching
// outside it, or from outside) on a snapshot with fine cube distances
// (OctreeSnapshot::fineDistances(), big sparse scenes) first leaps through
// empty space: while the fine cube under the ray's point lies D >= 2 cubes
// from any solid one, the ray moves to where it leaves the cubes within
// D - 1 of it (one crossing time per axis, each leap counted as one node
// visited), and the exact walk starts there, as for a ray entering the
// grid at that time, so every hit stays bit for bit the same. The
// single-ray walk prefetches the first bricks of every level-4 node it
// enters (they are contiguous), so that the descent into one overlaps the
// steps before it. On the live tree each step is a probe resumed from the
// cursor's path. On x86-64 CPUs with popcnt, lzcnt, BMI1 and BMI2 the
// snapshot walks of castLocal and castMany run a second compilation of the
// same code for those instructions (a child's slot is one popcnt), chosen
// once per process; no FMA or AVX, so every time and hit is bit for bit
// the plain x86-64 walk's (castLocalBesideSolid keeps the plain one:
// ambient occlusion's rays measured slower on the other).
// VOXTREE_NO_POPCNT=1 in the environment forces the plain walk (CTest runs
// TestRaycaster both ways).

#include <voxtree/GridFrame.h>
#include <voxtree/LocalRay.h>
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>

#include <glm/vec3.hpp>

#include <limits>
#include <optional>
#include <span>

namespace voxtree {

class Octree;
class VoxelGrid;

/// A hit in world units.
struct RayHit {
    Index3 voxel;          ///< local index of the solid voxel hit
    glm::ivec3 normal{0};  ///< outward normal of the face entered; (0, 0, 0) at distance 0
    double distance = 0.0; ///< from the origin to `point`, in metres
    glm::dvec3 point{0.0}; ///< entry point (metres); on the entered face's plane exactly
};

/// A hit in local voxel units (t = distance in voxels along the unit direction).
struct LocalRayHit {
    Index3 voxel;
    glm::ivec3 normal{0};
    double t = 0.0;
};

class Raycaster {
public:
    /// Snapshots the tree (see OctreeSnapshot: O(nodes)); later edits of
    /// the tree are not seen: make a new Raycaster after editing.
    Raycaster(const Octree& tree, const GridFrame& frame);
    explicit Raycaster(const VoxelGrid& grid);

    /// The first solid voxel along the world ray, within maxDistance metres.
    /// @throw Error(InvalidArgument) as described in the header comment.
    std::optional<RayHit> cast(glm::dvec3 origin, glm::dvec3 direction,
                               double maxDistance = std::numeric_limits<double>::infinity()) const;

    /// The traversal itself, in local units, on any snapshot: the first solid
    /// voxel with entry time t <= maxT (maxT >= 0, may be infinite). When
    /// `steps` is given it receives the number of nodes visited (empty cells
    /// of the ray index skipped plus the voxel hit; a segment whose
    /// surroundings hold nothing solid counts one), for tests and benchmarks.
    /// @note The traversal keeps its path on the stack: `cursor` is not used
    /// (kept so that callers holding one per thread need not change).
    static std::optional<LocalRayHit> castLocal(const OctreeSnapshot& snapshot, const LocalRay& ray, double maxT,
                                                OctreeSnapshot::Cursor& cursor, std::uint64_t* steps = nullptr);
    /// castLocal() for rays that start beside a solid voxel (ambient
    /// occlusion's, from an exposed face's centre or its neighbour's):
    /// the same hit, bit for bit, for any ray, without the test of the
    /// segment's surroundings in the occupancy maps, which can never rule
    /// out such a ray (its box holds that voxel) and only costs it time.
    /// `steps` counts the walk's cells (where castLocal's maps decide a
    /// segment it counts one).
    static std::optional<LocalRayHit> castLocalBesideSolid(const OctreeSnapshot& snapshot, const LocalRay& ray,
                                                           double maxT, std::uint64_t* steps = nullptr);
    /// Many rays on a snapshot at once: hits[i] is exactly what
    /// castLocal(snapshot, rays[i], maxT[i], ...) returns (maxT of one entry
    /// applies to every ray), bit for bit. The traversals of a few rays are
    /// interleaved in this thread: each pauses after a descent into a child
    /// node of a level whose nodes are unlikely to be cached (over 512 KiB of
    /// them on this snapshot), the other rays step meanwhile, and the
    /// paused walks' next nodes are prefetched together, so the cache misses
    /// of independent rays overlap (faster than castLocal on scenes whose
    /// nodes do not fit the caches; on others about as fast).
    /// `steps`, when given, receives the sum over the rays.
    /// @throw Error(InvalidArgument) when hits.size() != rays.size(), or
    /// maxT.size() is neither 1 nor rays.size().
    /// @note every maxT must be >= 0 (VOXTREE_ASSERT), as for castLocal.
    static void castMany(const OctreeSnapshot& snapshot, std::span<const LocalRay> rays, std::span<const double> maxT,
                         std::span<std::optional<LocalRayHit>> hits, std::uint64_t* steps = nullptr);
    /// The same traversal on the live tree (Octree::probe): bitwise the same
    /// hit as on a snapshot of it, with no snapshot to build, at some cost
    /// per step (the tree's cursor checks for edits, and the snapshot's
    /// ray index takes cheaper steps). For a few rays between
    /// edits (picking in an editor).
    static std::optional<LocalRayHit> castLocal(const Octree& tree, const LocalRay& ray, double maxT,
                                                Octree::Cursor& cursor, std::uint64_t* steps = nullptr);

    const OctreeSnapshot& snapshot() const { return mSnapshot; }
    const GridFrame& frame() const { return mFrame; }

private:
    OctreeSnapshot mSnapshot;
    GridFrame mFrame;
};

/// One ray without keeping a Raycaster: traverses the live tree (no
/// snapshot, so nothing to rebuild after an edit); the result is the one a
/// Raycaster of the same tree gives. For many rays, keep a Raycaster.
std::optional<RayHit> raycast(const Octree& tree, const GridFrame& frame, glm::dvec3 origin, glm::dvec3 direction,
                              double maxDistance = std::numeric_limits<double>::infinity());
std::optional<RayHit> raycast(const VoxelGrid& grid, glm::dvec3 origin, glm::dvec3 direction,
                              double maxDistance = std::numeric_limits<double>::infinity());

} // namespace voxtree
