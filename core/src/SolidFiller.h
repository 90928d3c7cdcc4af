#pragma once
// Private to the voxelizer: which voxel centres are inside a mesh, by rays
// along voxel columns. For a ray axis a, every column (u, v) of voxel
// centres is crossed by the triangles whose projection contains its centre;
// the crossings sorted along a give the winding number (or parity) at each
// voxel centre.
//
// Ties are broken by simulation of simplicity: the ray is treated as moved
// by (eps, eps^2) in (u, v), and each edge's test is evaluated with its
// endpoints in one canonical order, so two triangles sharing an edge always
// agree on which side a ray passes and a ray through an edge or a vertex of
// a closed mesh is counted exactly once. Triangles seen edge-on are skipped.
// A crossing exactly at a voxel centre counts as before the centre.

#include "BrickMap.h"

#include <voxtree/Coord.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace voxtree {

class SolidFiller {
public:
    struct Crossing {
        std::uint64_t column; ///< u + du * v, relative to the region
        double t;             ///< position along the ray axis, local voxel units
        int sign;             ///< +1 entering (normal against the ray), -1 leaving
    };

    /// Columns of `region` (local voxel indices, inclusive) along axis `a`.
    SolidFiller(int axis, const Box& region);

    int axis() const { return mA; }
    std::uint64_t columns() const { return std::uint64_t(mDu) * std::uint64_t(mDv); }
    /// The row of bricks (local v index / 4) holding `column`; the columns
    /// of one brick row are consecutive in column order.
    std::uint64_t brickRow(std::uint64_t column) const
    {
        return (column / std::uint64_t(mDu) + std::uint64_t(mV0)) >> 2;
    }

    /// Appends the crossings of one triangle (vertices in local voxel units).
    void cross(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, std::vector<Crossing>& out) const;

    enum class Rule { NonZero, Odd };
    /// Marks the inside voxel centres of the columns in [firstColumn,
    /// endColumn) given the crossings of exactly those columns, sorted by
    /// (column, t).
    void fill(const Crossing* begin, const Crossing* end, Rule rule, BrickMap& out) const;

    static bool before(const Crossing& x, const Crossing& y)
    {
        return x.column != y.column ? x.column < y.column : x.t < y.t;
    }

private:
    /// Ors voxels [a0, a1) of column (u, v) into acc[brick along a - ba0],
    /// widening [lo, hi] (brick indices along a) to the bricks touched.
    void runInto(std::int64_t u, std::int64_t v, std::int64_t a0, std::int64_t a1, std::int64_t ba0, std::uint64_t* acc,
                 std::int64_t& lo, std::int64_t& hi) const;

    int mA, mU, mV;
    Box mRegion;
    std::int64_t mDu, mDv;
    std::int64_t mV0; ///< local v index of the region's first column
};

} // namespace voxtree
