#pragma once
// The one home for Voxtree's coordinate math: voxel indices, boxes, octree
// levels and child indices, brick bits, and world <-> voxel conversion.
//
// Conventions (used everywhere, core and editor alike):
// - A voxel index (i, j, k) names the voxel whose MINIMUM corner is at
//   origin + (i, j, k) * voxelSize. Its centre is half a voxel further.
// - Local indices address an octree's grid: [0, 2^levels) per axis.
//   Global indices address the infinite world grid and are int64; a
//   GridFrame maps one to the other with an integer offset.
// - Level 0 is the voxel; a node at level k covers 2^k voxels per axis and
//   its children are at level k - 1. The child index of a point inside a
//   node at level k is bit (k-1) of x | (bit (k-1) of y) << 1 | ... << 2.
// - A brick is the 4x4x4 block of voxels under a level-2 node; voxel
//   (x, y, z) is bit (x & 3) | (y & 3) << 2 | (z & 3) << 4 of its mask.
// - World -> voxel uses floor semantics: a point exactly on a voxel
//   boundary belongs to the voxel above it. A point within 4 ulps of a
//   boundary (relative to the quotient) counts as on it, so decimal input
//   such as 0.3 m with 0.1 m voxels lands in voxel 3, as users expect, and
//   the min corner of every voxel maps back to that voxel.

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <optional>

namespace voxtree {

/// Deepest supported octree: 2^21 = 2,097,152 voxels per axis, so that three
/// local indices pack into one 64-bit key.
inline constexpr int kMaxLevels = 21;
/// Shallowest supported octree: one node of 2x2x2 voxels.
inline constexpr int kMinLevels = 1;
/// Largest |index| that world conversion hands out (2^44, about 1.8e7 m
/// with 1 micrometre voxels, 1.8e10 m with 1 mm voxels): below it the
/// 4-ulp boundary tolerance stays under 1/60 of a voxel, so every voxel's
/// boundaries and centre are told apart exactly.
inline constexpr std::int64_t kMaxWorldIndex = std::int64_t{1} << 44;

struct Index3 {
    std::int64_t x = 0;
    std::int64_t y = 0;
    std::int64_t z = 0;

    friend constexpr bool operator==(const Index3&, const Index3&) = default;
    friend constexpr auto operator<=>(const Index3&, const Index3&) = default;
    friend constexpr Index3 operator+(Index3 a, Index3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend constexpr Index3 operator-(Index3 a, Index3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
};

/// An axis-aligned box of voxel indices, both corners INCLUSIVE.
/// Empty when max < min on any axis.
struct Box {
    Index3 min;
    Index3 max{-1, -1, -1};

    constexpr bool empty() const { return max.x < min.x || max.y < min.y || max.z < min.z; }
    constexpr bool contains(Index3 p) const
    {
        return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z && p.z <= max.z;
    }
    constexpr bool contains(const Box& b) const { return b.empty() || (contains(b.min) && contains(b.max)); }
    /// Number of voxels; a full 2^21 cube (2^63) still fits in uint64.
    constexpr std::uint64_t volume() const
    {
        if (empty())
            return 0;
        return std::uint64_t(max.x - min.x + 1) * std::uint64_t(max.y - min.y + 1) * std::uint64_t(max.z - min.z + 1);
    }
    friend constexpr bool operator==(const Box&, const Box&) = default;
};

constexpr Box intersect(const Box& a, const Box& b)
{
    return {{std::max(a.min.x, b.min.x), std::max(a.min.y, b.min.y), std::max(a.min.z, b.min.z)},
            {std::min(a.max.x, b.max.x), std::min(a.max.y, b.max.y), std::min(a.max.z, b.max.z)}};
}

constexpr bool overlaps(const Box& a, const Box& b)
{
    return !intersect(a, b).empty();
}

/// Voxels per axis of a node at `level`.
constexpr std::int64_t nodeSize(int level)
{
    return std::int64_t{1} << level;
}

/// The box covered by the node at `level` that contains local voxel p.
constexpr Box nodeBox(Index3 p, int level)
{
    const std::int64_t mask = ~(nodeSize(level) - 1);
    const Index3 lo{p.x & mask, p.y & mask, p.z & mask};
    const std::int64_t s = nodeSize(level) - 1;
    return {lo, {lo.x + s, lo.y + s, lo.z + s}};
}

/// Which of the 8 children of a level-(childLevel+1) node holds (x, y, z).
constexpr unsigned childIndex(std::uint32_t x, std::uint32_t y, std::uint32_t z, int childLevel)
{
    return ((x >> childLevel) & 1u) | (((y >> childLevel) & 1u) << 1) | (((z >> childLevel) & 1u) << 2);
}

/// Spreads the low 21 bits of v to every third bit (bit i -> bit 3i).
constexpr std::uint64_t spreadBits3(std::uint32_t v)
{
    std::uint64_t x = v & 0x1FFFFFu;
    x = (x | x << 32) & 0x1F00000000FFFFull;
    x = (x | x << 16) & 0x1F0000FF0000FFull;
    x = (x | x << 8) & 0x100F00F00F00F00Full;
    x = (x | x << 4) & 0x10C30C30C30C30C3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

/// Morton (Z-order) key of a local voxel: bits x0 y0 z0 x1 y1 z1 ... from
/// the lowest. childIndex(x, y, z, l) == (mortonKey(x, y, z) >> 3l) & 7.
constexpr std::uint64_t mortonKey(std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    return spreadBits3(x) | spreadBits3(y) << 1 | spreadBits3(z) << 2;
}

/// Child index at childLevel from a Morton key (see mortonKey).
constexpr unsigned childOfKey(std::uint64_t key, int childLevel)
{
    return unsigned(key >> (3 * childLevel)) & 7u;
}

/// Offset, in voxels, of child `child` inside its parent at level childLevel+1.
constexpr Index3 childOffset(unsigned child, int childLevel)
{
    const std::int64_t s = nodeSize(childLevel);
    return {(child & 1u) ? s : 0, (child & 2u) ? s : 0, (child & 4u) ? s : 0};
}

/// Bit of voxel (x, y, z) inside its brick's 64-bit mask.
constexpr unsigned brickBit(std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    return (x & 3u) | ((y & 3u) << 2) | ((z & 3u) << 4);
}

/// Local offset (0..3 per axis) of brick bit `bit`.
constexpr Index3 brickBitOffset(unsigned bit)
{
    return {bit & 3u, (bit >> 2) & 3u, (bit >> 4) & 3u};
}

/// Mask of the brick bits inside `box`, for the brick whose min corner is
/// `brickOrigin` (box given in the same local indices).
constexpr std::uint64_t brickMask(const Box& box, Index3 brickOrigin)
{
    std::uint64_t m = 0;
    for (unsigned bit = 0; bit < 64; ++bit)
        if (box.contains(brickOrigin + brickBitOffset(bit)))
            m |= std::uint64_t{1} << bit;
    return m;
}

/// Integer floor division for any sign (b > 0).
constexpr std::int64_t floorDiv(std::int64_t a, std::int64_t b)
{
    const std::int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/// Global voxel index along one axis of world coordinate `w` for voxels of
/// size `voxelSize` whose index 0 starts at world 0. Returns nullopt when w
/// is not finite or the index would exceed kMaxWorldIndex.
inline std::optional<std::int64_t> worldToIndex(double w, double voxelSize)
{
    const double q = w / voxelSize;
    if (!std::isfinite(q) || std::abs(q) > double(kMaxWorldIndex))
        return std::nullopt;
    const double n = std::nearbyint(q);
    const double tolerance = 4.0 * DBL_EPSILON * std::max(1.0, std::abs(q));
    if (std::abs(q - n) <= tolerance)
        return std::int64_t(n);
    return std::int64_t(std::floor(q));
}

/// World coordinate of the minimum corner of global voxel `index`.
/// worldToIndex(indexToWorldMin(i, s), s) == i for every |i| <= kMaxWorldIndex.
inline double indexToWorldMin(std::int64_t index, double voxelSize)
{
    return double(index) * voxelSize;
}

/// World coordinate of the centre of global voxel `index`.
inline double indexToWorldCentre(std::int64_t index, double voxelSize)
{
    return (double(index) + 0.5) * voxelSize;
}

} // namespace voxtree
