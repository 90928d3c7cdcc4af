#pragma once
// Turns a TriangleMesh into voxels of an octree.
//
// Modes (voxels are closed boxes [i, i+1] x [j, j+1] x [k, k+1] in voxel
// units; see voxtree/Coord.h for the index convention):
// - Conservative: a voxel is solid exactly when its closed box intersects a
//   triangle (separating-axis test, 13 axes, done in double in voxel units
//   relative to the voxel). Watertight by construction; a face lying exactly
//   on a voxel plane marks the voxels on both sides of it.
// - Thin: a voxel is solid when a triangle meets the voxel's inscribed
//   octahedron ("diamond": points within L1 distance 1/2 of the centre),
//   again an exact separating-axis test (23 axes) with a 1e-9 voxel margin.
//   Any 6-connected path of voxel centres from one side of a closed surface
//   to the other crosses a segment between two adjacent centres, and those
//   two diamonds cover the segment, so no 6-connected flood fill leaks.
// - Solid: a voxel is solid when its centre is inside the mesh. Closed,
//   consistently oriented meshes use one ray per voxel column along x with
//   the non-zero winding rule (overlapping closed parts unite); closed but
//   inconsistently oriented ones use ray parity; open or non-manifold meshes
//   take a majority vote of parity along x, y and z. Result::insideMethod
//   says which ran. Rays use a symbolic perturbation, so a ray through a
//   shared edge or vertex is counted exactly once.
//
// World alignment: the frame's origin is a whole number of voxels from the
// world origin (GridFrame::snapped), never the mesh's bounds, so meshes
// voxelized separately with the same voxel size line up voxel for voxel.
// Vertices within 4 ulps of a voxel plane are put on it, as
// worldToIndex() does.
//
// Work is split over threads in every mode, each gathering its own list of
// 4x4x4 bricks: triangles in chunks (surface modes, and the ray crossings of
// solid mode), columns in bands of whole brick rows (solid mode's fill, on
// each axis of the vote), key ranges (the vote's majority). The
// Morton-sorted lists are united and built into the octree in one bottom-up
// pass (Octree::fromSortedBricks); the result does not depend on the thread
// count. Progress is reported from the calling thread;
// cancelling (progress returns false) throws Error(Cancelled) and leaves
// every input, and voxelizeInto()'s target, unchanged.

#include <voxtree/GridFrame.h>
#include <voxtree/Progress.h>
#include <voxtree/TriangleMesh.h>
#include <voxtree/VoxelGrid.h>

#include <cstdint>
#include <string>

namespace voxtree {

class Voxelizer {
public:
    enum class Mode { Conservative, Thin, Solid };
    enum class InsideMethod { None, WindingX, ParityX, ParityVoteXYZ };

    struct Options {
        Mode mode = Mode::Conservative;
        /// Voxel size in metres; when 0, `resolution` decides.
        double voxelSize = 0.0;
        /// Voxels across the longest side of the mesh's bounds (used when
        /// voxelSize is 0): voxelSize = longest side / resolution, which
        /// must lie within GridFrame's voxel sizes (else InvalidArgument,
        /// naming the resolutions that fit; never a silently other size).
        int resolution = 0;
        /// Worker threads; 0 means std::thread::hardware_concurrency().
        unsigned threads = 0;
        /// Budgets checked against the estimate before any work; 0 = none.
        std::uint64_t maxVoxels = 0;
        std::uint64_t maxBytes = 0;
    };

    /// What a run will make, computed from the mesh alone, before any work.
    struct Estimate {
        GridFrame frame;
        int levels = 0;
        std::uint64_t voxels = 0; ///< expected solid voxels (rough, usually high)
        std::uint64_t bytes = 0;  ///< peak memory: working sets and the octree
    };

    struct Result {
        VoxelGrid grid{1, GridFrame()};
        Estimate estimate;
        std::uint64_t triangles = 0;           ///< triangles voxelized
        std::uint64_t degenerateTriangles = 0; ///< zero-area ones (they still mark what they touch in surface modes)
        InsideMethod insideMethod = InsideMethod::None;
        unsigned threads = 1;
        double seconds = 0.0;
    };

    static const char* name(Mode m);
    static const char* name(InsideMethod m);
    /// @throw Error(InvalidArgument) for an unknown name.
    static Mode modeFromName(const std::string& name);

    /// The voxel size `options` asks for on this mesh.
    /// @throw Error(InvalidArgument) when neither or an invalid size or
    /// resolution is given, or the mesh is empty.
    static double voxelSizeFor(const TriangleMesh& mesh, const Options& options);

    /// Frame, levels, voxel count and memory for voxelize(mesh, options).
    /// @throw Error(InvalidArgument) as voxelSizeFor(); Error(OutOfRange)
    /// when the mesh spans more than 2^21 voxels or lies beyond the frame's
    /// reach.
    static Estimate estimate(const TriangleMesh& mesh, const Options& options);

    /// Voxelizes into a new grid whose frame and levels fit the mesh.
    /// @throw Error(Budget) with the estimate when it exceeds a budget,
    /// Error(Cancelled), and the errors of estimate().
    static Result voxelize(const TriangleMesh& mesh, const Options& options, const ProgressFn& progress = {});

    /// Voxelizes in `target`'s frame and adds the voxels to it (union);
    /// parts of the mesh outside the target's grid are clipped. The voxel
    /// size of `options` is ignored. On any exception target is unchanged.
    static Result voxelizeInto(VoxelGrid& target, const TriangleMesh& mesh, const Options& options,
                               const ProgressFn& progress = {});
};

} // namespace voxtree
