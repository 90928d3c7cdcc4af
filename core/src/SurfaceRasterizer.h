#pragma once
// Private to the voxelizer: the conservative and thin surface tests applied
// to one triangle, visiting only the voxels that can pass. For a triangle
// whose normal is largest along axis w it walks the columns along w of the
// triangle's bounding box, rejects a column by the three edge axes that do
// not depend on w, and tests only the few voxels of the column the plane
// can reach (a range computed with a safety margin; the exact plane test
// still decides). Results are bit-identical to testing every voxel of the
// bounding box with TriangleVoxelTest (see rasterizeBruteForce).

#include "BrickMap.h"

#include <voxtree/Coord.h>
#include <voxtree/TriangleVoxelTest.h>

namespace voxtree {

class SurfaceRasterizer {
public:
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
    template <int W>
    void sweep(const TriangleVoxelTest& t, const std::int64_t lo[3], const std::int64_t hi[3], BrickMap& out) const;
    bool accept(const TriangleVoxelTest& t, const TriangleVoxelTest::Relative& r) const
    {
        return !mThin || t.overlapsDiamond(r);
    }

    bool mThin;
    Box mClip;
};

} // namespace voxtree
