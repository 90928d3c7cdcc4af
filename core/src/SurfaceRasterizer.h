#pragma once
// Private to the voxelizer: the conservative and thin surface tests applied
// to one triangle, visiting only the voxels that can pass. For a triangle
// whose normal is largest along axis w it walks the rows (u) and columns (v)
// of the triangle's bounding box; each separating axis is a linear form
// along the line where it varies (the three edge axes of w along a row, the
// plane and the other six edge axes along a column), so a division gives
// the range of columns, and of voxels in a column, that may pass and the
// range that surely passes (with a margin far above the rounding). Voxels
// in the sure range are marked without a test; only those within the
// margin of a range's end go through the exact TriangleVoxelTest
// expressions. Results are bit-identical to testing every voxel of the
// bounding box with TriangleVoxelTest (see rasterizeBruteForce).

#include "BrickMap.h"

#include <voxtree/Coord.h>
#include <voxtree/TriangleVoxelTest.h>

namespace voxtree {

class SurfaceRasterizer {
public:
    /// Triangles whose clipped bounds span at most kSmallBox voxels on
    /// every axis take smallBox when the CPU has AVX-512 (and the
    /// environment variable VOXTREE_NO_AVX512 is unset or 0): every voxel
    /// of the box through the same exact expressions, 8 voxels of a row at
    /// a time, the rows' results as bit masks written brick by brick.
    static constexpr int kSmallBox = 8;
    static bool smallBoxEnabled();

    /// `clip` limits the voxels written (local indices, inclusive), e.g. the
    /// grid's bounds.
    SurfaceRasterizer(bool thin, const Box& clip) : mThin(thin), mClip(clip) {}

    /// Voxels the triangle (in local voxel units) marks, or'ed into `out`.
    void rasterize(const TriangleVoxelTest& t, BrickMap& out) const;

    /// Same result by testing every voxel of the bounding box: the plain
    /// loop, kept for tests and as the benchmark's baseline.
    void rasterizeBruteForce(const TriangleVoxelTest& t, BrickMap& out) const;

    /// Voxel index range [lo, hi] whose closed voxels [i, i+1] meet the
    /// closed interval [a, b], clipped to [clipLo, clipHi].
    /// The clipped voxel index box of t's bounds; false when it is empty.
    bool clippedBounds(const TriangleVoxelTest& t, std::int64_t lo[3], std::int64_t hi[3]) const;
    static void range(double a, double b, std::int64_t clipLo, std::int64_t clipHi, std::int64_t& lo, std::int64_t& hi);

private:
    void smallBox(const TriangleVoxelTest& t, const std::int64_t lo[3], const std::int64_t hi[3], BrickMap& out) const;
    template <int W>
    void sweep(const TriangleVoxelTest& t, const std::int64_t lo[3], const std::int64_t hi[3], BrickMap& out) const;
    /// Thin mode's slack on the diamond test, voxel units.
    static constexpr double kDiamondMargin = 1e-9;
    bool accept(const TriangleVoxelTest& t, const TriangleVoxelTest::Relative& r) const
    {
        return !mThin || t.overlapsDiamond(r, kDiamondMargin);
    }

    bool mThin;
    Box mClip;
};

} // namespace voxtree
