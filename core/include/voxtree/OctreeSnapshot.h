#pragma once
// A read-only copy of an Octree's structure laid out for traversal (ray
// casting, ambient occlusion): which node answers a point query, at which
// level, and each node's solid fraction (the mip chain of cone tracing).
//
// Why a copy: Octree's public API answers "is this voxel solid?" but not "at
// which level did the descent stop?", which is what lets a ray skip a whole
// empty node. Until Octree offers that (see probe() below for the exact
// call wanted), the snapshot rebuilds the same storage from the public
// forEachLeaf(): records at levels >= 3 (child mask bits 0-7, full mask bits
// 8-15, index of the first stored child bits 32-63, only partial children
// stored, contiguously, in child order) and one 64-bit brick per partial
// level-2 node (voxel bit as in voxtree/Coord.h's brickBit).
//
// Invariants:
// - the snapshot is a pure function of the tree's set of solid voxels
//   (built in Morton order), so two snapshots of equal trees are equal word
//   for word and every result computed from one is reproducible;
// - it does not follow later edits of the tree: rebuild it (cost: one walk
//   of the tree's leaves, O(nodes): 0.08 s for the 2M-voxel shell of a
//   1024^3 grid, 0.5 s for 1M random voxels, 0.04 s for the bunny at 512;
//   memory: the tree's node bytes plus 4 bytes per record for the
//   densities, plus 128 KiB for the dense top table of trees of 8 levels or
//   more, plus the ray index's wide nodes, see WideNode, plus a coarse
//   occupancy map of 2 or 8 KiB, see coarseRows(), and on snapshots of
//   512 KiB or more where it helps a fine one of 32 KiB, see fineRows(),
//   and from 2 MiB on the fine cubes' distances, 128 KiB, see
//   fineDistance()).
// Thread safety: all functions are const and may run concurrently; a
// Cursor belongs to one thread.

#include <voxtree/Coord.h>

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace voxtree {

class Octree;

class OctreeSnapshot {
public:
    /// Storage level of the 64-bit bricks (4x4x4 voxels).
    static constexpr int kBrickLevel = 2;

    explicit OctreeSnapshot(const Octree& tree);

    /// Levels of the source tree; the grid is [0, 2^levels) per axis.
    int levels() const { return mLevels; }
    /// Level of the stored root: max(levels(), 3) (a smaller tree is stored
    /// as a 3-level one whose grid is clipped, as in Octree).
    int topLevel() const { return mTop; }
    std::int64_t size() const { return nodeSize(mLevels); }
    bool inBounds(std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        return ((std::uint64_t(x) | std::uint64_t(y) | std::uint64_t(z)) >> mLevels) == 0;
    }
    bool empty() const { return mSolid == 0; }
    std::uint64_t solidVoxelCount() const { return mSolid; }
    /// Bytes held (records, bricks, densities).
    std::size_t bytes() const;

    /// The answer of a point query: the voxel is `solid` (inside a full node
    /// of `level`, 0 for a single voxel) or empty (inside an empty node of
    /// `level`, i.e. a child that is not stored and not full). Either way the
    /// whole node of `level` containing the point has the same answer.
    /// @note For trees of fewer than 3 levels an empty answer may name a
    /// level above levels(): that node is clipped by the grid.
    struct Probe {
        bool solid = false;
        int level = 0;
    };

    /// Remembers the path of the last probe so that the next one, nearby,
    /// resumes from the deepest shared ancestor. One per thread.
    class Cursor {
    private:
        friend class OctreeSnapshot;
        const OctreeSnapshot* mSnapshot = nullptr;
        std::uint32_t mX = 0, mY = 0, mZ = 0;
        int mValid = 0; ///< lowest level whose mIdx entry is an ancestor of (mX, mY, mZ)
        std::array<std::uint32_t, kMaxLevels + 3> mIdx{};
    };

    /// @note (x, y, z) must be inside the grid (VOXTREE_ASSERT): callers clip.
    Probe probe(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    /// False outside the grid.
    bool isSolid(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        return inBounds(x, y, z) && probe(cursor, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)).solid;
    }
    bool isSolid(std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        Cursor c;
        return isSolid(c, x, y, z);
    }

    /// Fraction of solid voxels, in [0, 1], of the node at `level` (0..levels())
    /// that contains (x, y, z), which must be inside the grid. Exact to float
    /// precision; 0 and 1 exactly for empty and full nodes.
    float density(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z, int level) const;

    /// A full logical node: its level (0 for a single voxel) and min corner.
    struct Leaf {
        int level = 0;
        Index3 min;
    };
    /// Calls fn for every leaf (full node, or solid voxel not inside one)
    /// that overlaps at least one of `regions`, once each, in Morton order;
    /// only the nodes overlapping a region are visited. Full nodes are
    /// reported whole (they may reach outside the regions).
    void forEachLeaf(std::span<const Box> regions, const std::function<void(const Leaf&)>& fn) const;

    /// The ray index: a 64-tree over the same voxels, for ray traversal
    /// (Raycaster). A wide node at an even level L >= 4 covers 2^L voxels
    /// per axis as 4x4x4 cells of level L - 2, numbered in Morton order
    /// (wideCell()); `occupied` has a bit per cell holding a solid voxel,
    /// `full` per cell entirely solid (a subset of occupied). The partial
    /// cells (occupied, not full) are stored in Morton order from `first`:
    /// wide nodes of level L - 2, or, for L = 4, bricks (bricks(): one
    /// 64-bit mask of 4x4x4 voxels per partial level-2 node, bit brickBit()).
    /// The root, wideNodes(wideTopLevel())[0], is the one node of level
    /// wideTopLevel() = max(4, topLevel() rounded up to even); cells outside
    /// the grid are empty.
    /// Invariant: a pure function of the solid voxels, like the rest; its
    /// memory follows the partial nodes (wideBytes(): 24 bytes per partial
    /// node of an even level >= 4; the bricks are shared with the octree).
    struct WideNode {
        std::uint64_t occupied = 0;
        std::uint64_t full = 0;
        std::uint32_t first = 0;
        std::uint32_t unused = 0;
        friend bool operator==(const WideNode&, const WideNode&) = default;
    };
    int wideTopLevel() const { return mWideTop; }
    /// @note level must be even, 4 <= level <= wideTopLevel().
    std::span<const WideNode> wideNodes(int level) const { return mWide[std::size_t(level)]; }
    std::span<const std::uint64_t> bricks() const { return mWords[kBrickLevel]; }
    /// Morton number (0..63) of cell (i, j, k), each 0..3, of a wide node.
    static constexpr unsigned wideCell(unsigned i, unsigned j, unsigned k)
    {
        constexpr unsigned spread[4] = {0u, 1u, 8u, 9u};
        return spread[i & 3u] | (spread[j & 3u] << 1) | (spread[k & 3u] << 2);
    }
    /// Bytes of the wide nodes (included in bytes()).
    std::size_t wideBytes() const;

    /// A coarse occupancy map of the grid, for a quick "is anything solid
    /// in this box?" (Raycaster's test of a short segment's surroundings):
    /// the grid cut into cubes of 2^coarseLevel() voxels, 2^coarseSideBits()
    /// per axis; cube (x, y, z) is bit x of word
    /// coarseRows()[z << coarseSideBits() | y], set exactly when a solid
    /// voxel lies in it.
    /// Invariant: coarseSideBits() is min(levels(), 5 or 4): 5 (a map of
    /// 8 KiB) when the rest of the snapshot takes 128 KiB or more, 4 (2 KiB)
    /// below, so the map stays under 1/16 of the rest (or 2 KiB); small grids
    /// get cubes of one voxel. Included in bytes(); a pure function of the
    /// solid voxels, like the rest.
    int coarseLevel() const { return mCoarseLevel; }
    int coarseSideBits() const { return mCoarseSideBits; }
    std::span<const std::uint64_t> coarseRows() const { return mCoarse; }
    /// How many cubes of the coarse map hold solid voxels (its bits set).
    std::uint64_t coarseSolidCubes() const { return mCoarseSolid; }
    /// A second, finer occupancy map of the same layout (cube (x, y, z) is
    /// bit x of fineRows()[z << fineSideBits() | y]), which Raycaster asks
    /// when the coarse one cannot rule a box out: cubes of 2^fineLevel()
    /// voxels, 64 per axis (fineSideBits() = 6, 32 KiB), one word per row.
    /// Invariant: it exists only when the rest of the snapshot (without
    /// either map) takes 512 KiB or more (so it stays under 1/16 of it), the
    /// grid has 6 levels or more, the coarse map has 32 cubes per axis and
    /// fewer than 3/4 of them solid, and fewer than 3/4 of its own cubes are
    /// solid (a dense map rules nothing out); otherwise fineRows() is empty
    /// and fineSideBits() 0. Included in bytes(); a pure function of the
    /// solid voxels, like the rest.
    int fineLevel() const { return mFineLevel; }
    int fineSideBits() const { return mFineSideBits; }
    std::span<const std::uint64_t> fineRows() const { return mFine; }
    std::uint64_t fineSolidCubes() const { return mFineSolid; }
    /// The fine map's cubes' distances, for Raycaster's leaps through empty
    /// space: fineDistance(x, y, z) is the Chebyshev distance, in cubes, from
    /// fine cube (x, y, z) to the nearest solid one (0 for a solid cube, 1
    /// beside one), capped at kMaxFineDistance; cubes outside the grid count
    /// as empty. So every cube within fineDistance() - 1 of it on each axis
    /// holds nothing solid. Stored as 4 bits per cube, two cubes a byte (cube
    /// index x | y << 6 | z << 12, the even one in the low half):
    /// fineDistances() is 128 KiB.
    /// Invariant: it exists exactly when the fine map does and the rest of
    /// the snapshot (without the maps) takes 2 MiB or more, so that it stays
    /// under 1/16 of it; otherwise fineDistances() is empty. Included in
    /// bytes(); a pure function of the solid voxels, like the rest.
    static constexpr int kMaxFineDistance = 15;
    std::span<const std::uint8_t> fineDistances() const { return mFineDistance; }
    /// @note fineDistances() must not be empty; x, y, z in [0, 64).
    unsigned fineDistance(std::uint32_t x, std::uint32_t y, std::uint32_t z) const
    {
        const std::uint32_t i = x | (y << kFineSideBits) | (z << (2 * kFineSideBits));
        return unsigned(mFineDistance[i >> 1] >> ((i & 1u) * 4u)) & 15u;
    }

    friend bool operator==(const OctreeSnapshot&, const OctreeSnapshot&) = default;

private:
    void visitLeaves(int level, std::uint32_t idx, Index3 origin, std::span<const Box> regions,
                     const std::function<void(const Leaf&)>& fn) const;

    static constexpr unsigned childMaskOf(std::uint64_t r) { return unsigned(r & 0xFFu); }
    static constexpr unsigned fullMaskOf(std::uint64_t r) { return unsigned((r >> 8) & 0xFFu); }
    static constexpr std::uint32_t firstChildOf(std::uint64_t r) { return std::uint32_t(r >> 32); }
    /// Bits set in an 8-bit mask, by table (baseline x86-64 has no popcnt).
    static constexpr std::array<std::uint8_t, 256> kPop8 = [] {
        std::array<std::uint8_t, 256> t{};
        for (unsigned i = 0; i < 256; ++i)
            for (unsigned b = 0; b < 8; ++b)
                t[i] = std::uint8_t(t[i] + ((i >> b) & 1u));
        return t;
    }();
    static constexpr std::uint32_t childSlot(std::uint64_t r, unsigned child)
    {
        return firstChildOf(r) + kPop8[childMaskOf(r) & ((1u << child) - 1u)];
    }
    /// Brick bits of the 8 level-1 sub-blocks (2x2x2) of a brick, by child index.
    static constexpr std::array<std::uint64_t, 8> kSubBlock = [] {
        std::array<std::uint64_t, 8> m{};
        for (unsigned bit = 0; bit < 64; ++bit) {
            const Index3 o = brickBitOffset(bit);
            m[childIndex(std::uint32_t(o.x), std::uint32_t(o.y), std::uint32_t(o.z), 1)] |= std::uint64_t{1} << bit;
        }
        return m;
    }();

    void prepare(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    void fillTable(int level, std::uint32_t idx, Index3 origin);

    int mLevels = 0;
    int mTop = 0;
    std::uint64_t mSolid = 0;
    /// mWords[level]: records (level >= 3) or bricks (level 2); the root is
    /// mWords[mTop][0].
    std::array<std::vector<std::uint64_t>, kMaxLevels + 1> mWords;
    /// mDensity[level][i]: solid fraction of record i at level >= 3.
    std::array<std::vector<float>, kMaxLevels + 1> mDensity;
    /// A dense index of the nodes at mTableLevel (at most 2^15 entries), so
    /// that a probe far from the previous one skips the levels above: entry
    /// kTablePartial | record index, or the answer of a uniform node
    /// (kTableSolid, level in the low byte). mTableLevel = mTop disables it.
    static constexpr std::uint32_t kTablePartial = 1u << 31, kTableSolid = 1u << 30;
    static constexpr int kTableBits = 5; ///< levels the table spans
    int mTableLevel = 0;
    std::vector<std::uint32_t> mTable;
    /// The ray index (see WideNode): mWide[L] for even L in [4, mWideTop].
    int mWideTop = 0;
    std::array<std::vector<WideNode>, kMaxLevels + 2> mWide;
    void buildWide(const std::vector<std::vector<std::uint64_t>>& lists);
    /// The coarse map (see coarseRows()), built last: its size follows bytes().
    int mCoarseLevel = 0;
    int mCoarseSideBits = 0;
    std::uint64_t mCoarseSolid = 0;
    std::vector<std::uint64_t> mCoarse;
    /// The fine map (see fineRows()), built with the coarse one.
    static constexpr int kFineSideBits = 6;
    int mFineLevel = 0;
    int mFineSideBits = 0;
    std::uint64_t mFineSolid = 0;
    std::vector<std::uint64_t> mFine;
    /// The fine cubes' distances (see fineDistances()), built from mFine.
    std::vector<std::uint8_t> mFineDistance;
    void buildFineDistances();
    void buildCoarse(const std::vector<std::vector<std::uint64_t>>& lists);
    /// Fills rows with the map of 2^sideBits cubes per axis; returns its bits set.
    std::uint64_t buildMap(const std::vector<std::vector<std::uint64_t>>& lists, int sideBits,
                           std::vector<std::uint64_t>& rows) const;
};

inline void OctreeSnapshot::prepare(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
{
    if (c.mSnapshot != this) {
        c.mSnapshot = this;
        c.mValid = mTop;
        c.mIdx[std::size_t(mTop)] = 0;
    } else {
        const std::uint32_t diff = (x ^ c.mX) | (y ^ c.mY) | (z ^ c.mZ);
        const int common = diff == 0 ? 0 : 32 - __builtin_clz(diff);
        c.mValid = std::max(c.mValid, common);
    }
    // Path entries above the table level are not kept: restart from the root.
    if (c.mValid > mTableLevel)
        c.mValid = mTop;
    c.mX = x;
    c.mY = y;
    c.mZ = z;
}

inline OctreeSnapshot::Probe OctreeSnapshot::probe(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
{
    prepare(c, x, y, z);
    int level = c.mValid;
    std::uint32_t idx = c.mIdx[std::size_t(level)];
    if (level > mTableLevel) {
        // Jump over the top levels with the dense table.
        const int b = mTop - mTableLevel, t = mTableLevel;
        const std::uint32_t e = mTable[(x >> t) | ((y >> t) << b) | ((z >> t) << (2 * b))];
        if (!(e & kTablePartial))
            return {bool(e & kTableSolid), int(e & 0xFFu)};
        level = mTableLevel;
        idx = e & ~kTablePartial;
        c.mIdx[std::size_t(level)] = idx;
        c.mValid = level;
    } else if (level == mTop) {
        const std::uint64_t r = mWords[std::size_t(level)][idx];
        if (childMaskOf(r) == 0 && (fullMaskOf(r) == 0 || fullMaskOf(r) == 0xFFu))
            return {fullMaskOf(r) != 0, mTop}; // the whole grid is empty or full
    }
    while (level > kBrickLevel) {
        const std::uint64_t r = mWords[std::size_t(level)][idx];
        const unsigned child = childIndex(x, y, z, level - 1);
        if ((fullMaskOf(r) >> child) & 1u) {
            c.mValid = level;
            return {true, level - 1};
        }
        if (!((childMaskOf(r) >> child) & 1u)) {
            c.mValid = level;
            return {false, level - 1};
        }
        idx = childSlot(r, child);
        c.mIdx[std::size_t(--level)] = idx;
    }
    c.mValid = kBrickLevel;
    const std::uint64_t brick = mWords[kBrickLevel][idx];
    const std::uint64_t sub = brick & kSubBlock[childIndex(x, y, z, 1)];
    if (sub == 0)
        return {false, 1};
    if (sub == kSubBlock[childIndex(x, y, z, 1)])
        return {true, 1};
    return {bool((brick >> brickBit(x, y, z)) & 1u), 0};
}

} // namespace voxtree
