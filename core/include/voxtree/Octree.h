#pragma once
// A sparse voxel octree of N levels over a 2^N cube of voxels.
//
// Logical model (what every public function talks about): level 0 nodes are
// voxels, the root is the one node at level N. A node exists only where a
// voxel below it is solid, and a node whose voxels are all solid has no
// children (it is "full", collapsed). The logical tree, and so every count
// and byte figure below, is a pure function of the set of solid voxels: after
// any sequence of edits it equals that of a tree built directly from the
// final set.
//
// Storage: nodes at levels >= 3 are 8-byte records (child mask, full mask,
// index of their stored children); the 4x4x4 voxels under a level-2 node are
// one 64-bit mask (a brick). Only partial children are stored, contiguously,
// in per-level NodePools; full children are a bit in the parent. A tree with
// fewer than 3 levels is stored as a 3-level one whose grid is clipped.
//
// Invariants (checked by validate() in debug tests):
// - no stored record is empty or entirely full, no brick is 0 or ~0;
// - a record's child and full masks are disjoint;
// - nothing is stored outside [0, 2^levels) on any axis.
//
// Node table: a tree whose storage top (max(levels, 3)) is at least 5 keeps,
// once its pools reserve 8 times the table's size (kTableMinRatio) and the
// budget allows, a dense array of the pool indices of the records at level
// max(3, top - 5) (kTableDepth; so at most 2^15 entries, 128 KiB), with
// NodePool::kNull where none is stored. A descent the cursor cannot shorten
// starts there instead of at the root. Point edits keep it current (it moves
// with the children blocks insertChild / removeChild reallocate); any other
// structural change leaves it stale (its generation differs), so queries
// ignore it until the next point edit or whole-tree edit rebuilds it. It is
// an index, not node storage: it counts in reservedBytes() but not bytes().
//
// Thread safety: const functions may run concurrently; edits may not run
// concurrently with anything. A Cursor belongs to one thread.

#include <voxtree/Coord.h>
#include <voxtree/Error.h>
#include <voxtree/NodePool.h>

#include <array>
#include <bit>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace voxtree {

class Octree {
public:
    /// @throw Error(InvalidArgument) unless kMinLevels <= levels <= kMaxLevels.
    explicit Octree(int levels);
    Octree(const Octree& other);
    Octree& operator=(const Octree& other);
    Octree(Octree&&) noexcept = default;
    Octree& operator=(Octree&&) noexcept = default;

    /// Storage level of the 64-bit bricks (4x4x4 voxels, brickBit order).
    static constexpr int kBrickLevel = 2;

    int levels() const { return mLevels; }
    /// Voxels per axis: 2^levels.
    std::int64_t size() const { return nodeSize(mLevels); }
    Box bounds() const { return {{0, 0, 0}, {size() - 1, size() - 1, size() - 1}}; }
    bool inBounds(std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        return ((std::uint64_t(x) | std::uint64_t(y) | std::uint64_t(z)) >> mLevels) == 0;
    }

    /// False outside the grid: nothing is solid there.
    bool isSolid(std::int64_t x, std::int64_t y, std::int64_t z) const;
    /// @throw Error(OutOfRange) when (x, y, z) is outside the grid; the tree is unchanged.
    void setSolid(std::int64_t x, std::int64_t y, std::int64_t z, bool solid);

    /// Remembers the path of the last access so that nearby accesses resume
    /// from the deepest shared node (like OpenVDB's ValueAccessor), and the
    /// last few bricks it reached, so that a scan alternating between a few
    /// places (the two sides of a shell, row after row) finds them again in
    /// one step. Any structural edit made without this cursor invalidates
    /// it, which it notices and recovers from by itself. Use one cursor per
    /// thread.
    class Cursor {
    private:
        friend class Octree;
        const Octree* mTree = nullptr;
        std::uint64_t mGeneration = ~std::uint64_t{0};
        std::uint32_t mX = 0, mY = 0, mZ = 0;
        /// mIdx[mValid..mKnown] are the stored ancestors of (mX, mY, mZ): mValid
        /// is the lowest, mKnown the highest (below mTop when the descent
        /// started from the tree's node table instead of the root).
        int mValid = 0;
        int mKnown = 0;
        /// The node at this level around (mX, mY, mZ) is uniformly mUniformSolid (-1: none known).
        int mUniformLevel = -1;
        bool mUniformSolid = false;
        std::array<std::uint32_t, kMaxLevels + 3> mIdx{};
        /// Recently reached bricks: brickKey() and pool(2) index, replaced
        /// first in, first out; kNoBrick marks a free slot. Valid under
        /// mGeneration, like the path: the cursor's own structural edits
        /// drop the entries under the level-3 node they changed.
        static constexpr int kBricks = 4;
        std::array<std::uint64_t, kBricks> mBrickKey = noBricks();
        std::array<std::uint32_t, kBricks> mBrickIdx{};
        unsigned mBrickNext = 0;
        static constexpr std::uint64_t kNoBrick = ~std::uint64_t{0};
        static constexpr std::array<std::uint64_t, kBricks> noBricks()
        {
            std::array<std::uint64_t, kBricks> a{};
            a.fill(kNoBrick);
            return a;
        }
    };
    bool isSolid(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        // Fast paths, inline: the voxel lies in the full or empty node the
        // last query ended in, in the brick the cursor stands on, or in one
        // of the bricks it reached last.
        if (cursor.mTree == this && cursor.mGeneration == mGeneration && inBounds(x, y, z)) {
            const auto ux = std::uint32_t(x), uy = std::uint32_t(y), uz = std::uint32_t(z);
            const std::uint32_t diff = (ux ^ cursor.mX) | (uy ^ cursor.mY) | (uz ^ cursor.mZ);
            if (cursor.mUniformLevel >= 0 && (diff >> cursor.mUniformLevel) == 0)
                return cursor.mUniformSolid;
            if (const std::uint32_t b = cachedBrick(cursor, ux, uy, uz, diff); b != NodePool::kNull)
                return (pool(2)[b] >> brickBit(ux, uy, uz)) & 1u;
        }
        return isSolidSlow(cursor, x, y, z);
    }
    void setSolid(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z, bool solid)
    {
        const auto ux = std::uint32_t(x), uy = std::uint32_t(y), uz = std::uint32_t(z);
        std::uint32_t b = NodePool::kNull;
        if (cursor.mTree == this && cursor.mGeneration == mGeneration && inBounds(x, y, z))
            b = cachedBrick(cursor, ux, uy, uz, (ux ^ cursor.mX) | (uy ^ cursor.mY) | (uz ^ cursor.mZ));
        if (b != NodePool::kNull) {
            std::uint64_t& w = pool(2)[b];
            const std::uint64_t m = std::uint64_t{1} << brickBit(ux, uy, uz);
            const std::uint64_t after = solid ? (w | m) : (w & ~m);
            if (after == w)
                return;
            if (after != 0 && after != ~std::uint64_t{0}) { // no collapse or prune: stays a partial brick
                w = after;
                mSolid = solid ? mSolid + 1 : mSolid - 1;
                return;
            }
        }
        setSolidSlow(cursor, x, y, z, solid);
    }

    /// The answer of a point query and the size of the node that gives it:
    /// the voxel is `solid` or empty, and so is every voxel of the node of
    /// `level` containing it (0: a voxel of a partial brick, known alone).
    /// That node is the largest uniform one the storage holds (a full or
    /// absent child of a stored record), which is what lets a ray skip it.
    /// Same contract as OctreeSnapshot::Probe: for trees of fewer than 3
    /// levels an empty answer may name a level above levels() (that node is
    /// clipped by the grid).
    struct Probe {
        bool solid = false;
        int level = 0;
    };
    /// @note (x, y, z) must be inside the grid (VOXTREE_ASSERT): callers clip.
    Probe probe(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
    {
        VOXTREE_ASSERT(inBounds(x, y, z));
        const bool solid = isSolid(cursor, x, y, z);
        // isSolid left the cursor in the uniform node that answered, if any
        // (the slow path stores it; the uniform fast path only answers from
        // inside it; the brick fast path leaves none).
        const std::uint32_t diff = (x ^ cursor.mX) | (y ^ cursor.mY) | (z ^ cursor.mZ);
        if (cursor.mUniformLevel >= 0 && (diff >> cursor.mUniformLevel) == 0)
            return {solid, cursor.mUniformLevel};
        return {solid, 0};
    }

    /// The 64 voxels of the 4x4x4 brick containing (x, y, z) (inside the
    /// grid) as a mask in brickBit order (voxtree/Coord.h): one probe instead
    /// of 64 point queries, for readers that scan whole blocks (meshing).
    /// Bits outside a grid smaller than a brick are 0.
    std::uint64_t brickBits(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
    {
        const Probe p = probe(cursor, x, y, z);
        // A uniform node of level >= 2 holds the whole brick. (A full brick
        // needs all 64 voxels inside the grid: a 1-level grid's brick is
        // always partial.)
        if (p.level >= kBrickLevel)
            return p.solid ? ~std::uint64_t{0} : 0;
        // A voxel of a partial brick: the one the cursor stands on or one of
        // its recent bricks (isSolid leaves the brick it answered from in one
        // of the two).
        const std::uint32_t b = cachedBrick(cursor, x, y, z, (x ^ cursor.mX) | (y ^ cursor.mY) | (z ^ cursor.mZ));
        VOXTREE_ASSERT(b != NodePool::kNull);
        return pool(kBrickLevel)[b];
    }

    /// Removes every voxel and releases the node storage.
    void clear();
    bool empty() const { return mSolid == 0; }
    std::uint64_t solidVoxelCount() const { return mSolid; }

    /// Sets every voxel of `box` (inclusive corners) solid or empty, in time
    /// proportional to the box's surface, not its volume.
    /// @throw Error(OutOfRange) unless box lies inside bounds(); an empty box is a no-op.
    void fillBox(const Box& box, bool solid = true);
    void clearBox(const Box& box) { fillBox(box, false); }

    /// One brick of a bulk build: the 4x4x4 voxels whose brick coordinates
    /// (local voxel index / 4 on each axis) have the Morton key
    /// mortonKey(bx, by, bz) == `key`; `mask` in brickBit layout.
    struct Brick {
        std::uint64_t key;
        std::uint64_t mask;
    };
    /// The tree whose solid voxels are the union of `bricks`, built in one
    /// bottom-up pass that writes records and bricks in order, with no
    /// point edits: full nodes collapse and nothing empty is stored, so the
    /// result is == to the tree made by setSolid on the same voxels.
    /// @note `bricks` must be sorted by key, non-decreasing; equal keys are
    /// ored together and zero masks are skipped.
    /// @throw Error(InvalidArgument) for bad levels or keys out of order;
    /// Error(OutOfRange) for a voxel outside the grid; Error(Budget) when
    /// the nodes may exceed the default memory budget.
    static Octree fromSortedBricks(int levels, std::span<const Brick> bricks);

    /// Union with `other`, voxel for voxel.
    /// @throw Error(InvalidArgument) when the levels differ.
    void merge(const Octree& other);

    /// A logical node: its level, its voxel box, and whether it is full.
    struct Node {
        int level = 0;
        Box bounds;
        bool full = false;
    };
    /// Logical node count per level, level 0 (voxels not inside a full
    /// node) first; levels() + 1 entries.
    std::vector<std::uint64_t> nodesPerLevel() const;
    /// Calls fn for every logical node at `level`, in Morton order.
    /// @throw Error(OutOfRange) unless 0 <= level <= levels().
    void forEachNode(int level, const std::function<void(const Node&)>& fn) const;
    /// Calls fn once per full logical node (the leaves), in Morton order:
    /// single voxels come as level-0 nodes.
    void forEachLeaf(const std::function<void(const Node&)>& fn) const;
    /// Calls fn(x, y, z) for every solid voxel, in Morton order. Full nodes
    /// are expanded voxel by voxel: prefer forEachLeaf for big solid regions.
    template <class F> void forEachVoxel(F&& fn) const;

    /// The most node storage this tree may reserve, in bytes; by default
    /// three quarters of the machine's physical memory. An edit that would
    /// need more throws Error(Budget) before it changes anything: box edits
    /// and merges are estimated up front (a box costs the nodes its faces
    /// cut), point edits reserve room before each structural change.
    void setMemoryBudget(std::size_t bytes) { mBudget = bytes; }
    std::size_t memoryBudget() const { return mBudget; }
    static std::size_t defaultMemoryBudget();
    /// Upper bound of the node bytes fillBox(box) may add: the partial nodes
    /// its faces cut at every level.
    double estimateFillBytes(const Box& box) const;

    /// Bytes of node storage in use (records and bricks, root included).
    std::size_t bytes() const;
    /// Bytes the node pools hold, including freed blocks and growth slack, and
    /// the node table (see the class comment).
    std::size_t reservedBytes() const;
    /// Rebuilds the storage without free blocks or slack; voxels unchanged.
    void compact();

    /// Same levels and the same solid voxels.
    bool operator==(const Octree& other) const;

    /// The canonical preorder encoding the project file stores: a record is
    /// its child mask and full mask (2 bytes), followed by its stored
    /// children in child order; a brick is its mask as 8 little-endian bytes.
    std::vector<std::uint8_t> encode() const;
    /// Inverse of encode(); validates everything, allocating at most a
    /// fixed multiple of data.size().
    /// @throw Error(Format) naming the first problem found.
    static Octree decode(int levels, std::span<const std::uint8_t> data);

    /// Checks the storage invariants; true when they all hold. For tests.
    bool validate() const;

private:
    enum class State : std::uint8_t { Empty, Full, Partial };
    struct Slot {
        State state = State::Empty;
        std::uint64_t word = 0; ///< record or brick mask when Partial
    };

    static constexpr unsigned childMaskOf(std::uint64_t r) { return unsigned(r & 0xFFu); }
    static constexpr unsigned fullMaskOf(std::uint64_t r) { return unsigned((r >> 8) & 0xFFu); }
    static constexpr std::uint32_t firstChildOf(std::uint64_t r) { return std::uint32_t(r >> 32); }
    static constexpr std::uint64_t makeRecord(unsigned childMask, unsigned fullMask, std::uint32_t first)
    {
        return std::uint64_t(childMask) | (std::uint64_t(fullMask) << 8) | (std::uint64_t(first) << 32);
    }
    /// Bits set in an 8-bit mask, by table: baseline x86-64 has no popcnt
    /// instruction and std::popcount would be a library call.
    static constexpr unsigned pop8(unsigned m) { return kPop8[m & 0xFFu]; }
    static constexpr std::array<std::uint8_t, 256> kPop8 = [] {
        std::array<std::uint8_t, 256> t{};
        for (unsigned i = 0; i < 256; ++i)
            t[i] = std::uint8_t((i & 1u) + ((i >> 1) & 1u) + ((i >> 2) & 1u) + ((i >> 3) & 1u) + ((i >> 4) & 1u) +
                                ((i >> 5) & 1u) + ((i >> 6) & 1u) + ((i >> 7) & 1u));
        return t;
    }();
    static constexpr std::uint32_t childSlot(std::uint64_t r, unsigned child)
    {
        return firstChildOf(r) + pop8(childMaskOf(r) & ((1u << child) - 1u));
    }

    /// Key of the brick holding (x, y, z) in Cursor::mBrickKey.
    static constexpr std::uint64_t brickKey(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return std::uint64_t(x >> 2) | (std::uint64_t(y >> 2) << 20) | (std::uint64_t(z >> 2) << 40);
    }
    /// The pool(2) index of the brick holding (x, y, z) when the cursor
    /// knows it (diff: the coordinates xor the cursor's), else kNull.
    static std::uint32_t cachedBrick(const Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                                     std::uint32_t diff)
    {
        if (c.mValid == 2 && diff < 4u)
            return c.mIdx[2];
        const std::uint64_t key = brickKey(x, y, z);
        for (int i = 0; i < Cursor::kBricks; ++i)
            if (c.mBrickKey[std::size_t(i)] == key)
                return c.mBrickIdx[std::size_t(i)];
        return NodePool::kNull;
    }
    static void rememberBrick(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t idx);
    static void forgetBricksNear(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z);

    NodePool& pool(int level) { return mPools[std::size_t(level)]; }
    const NodePool& pool(int level) const { return mPools[std::size_t(level)]; }
    void prepare(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    bool isSolidSlow(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const;
    void setSolidSlow(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z, bool solid);
    int startDescent(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    void extendPath(Cursor& cursor) const;
    std::uint32_t insertChild(const Cursor& cursor, int level, std::uint32_t parent, unsigned child,
                              std::uint64_t word);
    void removeChild(const Cursor& cursor, int level, std::uint32_t parent, unsigned child, bool becomesFull);
    bool tableFresh() const { return !mTable.empty() && mTableGeneration == mGeneration; }
    std::size_t tableIndex(std::uint32_t x, std::uint32_t y, std::uint32_t z) const
    {
        const int t = mTableLevel, d = mTop - mTableLevel;
        return std::size_t(x >> t) | (std::size_t(y >> t) << d) | (std::size_t(z >> t) << (2 * d));
    }
    void updateTable(const Cursor& cursor, std::uint64_t parentRecord, unsigned removedChild);
    void refreshTable();
    void tableRec(std::uint64_t record, int level, std::uint32_t x, std::uint32_t y, std::uint32_t z);
    void collapseOrPrune(Cursor& cursor, int level, bool full);
    void ensureHeadroom();
    [[noreturn]] void overBudget(double neededBytes, const char* what) const;

    Slot rootSlot() const;
    void setRoot(Slot s);
    void unpack(Slot s, int level, std::array<Slot, 8>& kids) const;
    static void unpackFrom(const Octree& tree, Slot s, int level, std::array<Slot, 8>& kids);
    Slot pack(int level, const std::array<Slot, 8>& kids);
    void releaseSlot(Slot s, int level);
    Slot copySubtree(const Octree& from, Slot s, int level);
    Slot fillRec(Slot node, int level, Index3 origin, const Box& box, bool solid);
    Slot mergeRec(Slot a, const Octree& other, Slot b, int level);
    std::uint64_t countSolid(Slot s, int level) const;
    void visit(Slot s, int level, Index3 origin, int minLevel, const std::function<void(const Node&)>& fn,
               bool leavesOnly) const;
    void recount();

    int mLevels;
    int mTop; ///< storage level of the root: max(mLevels, 3)
    std::array<NodePool, kMaxLevels + 1> mPools;
    std::uint64_t mSolid = 0;
    std::size_t mBudget = defaultMemoryBudget();
    int mEditsBeforeHeadroomCheck = 0; ///< structural point edits the pools can still take without growing
    std::uint64_t mGeneration = 0;     ///< bumped by every structural change; cursors compare it

    /// The node table: empty, or 8^(mTop - mTableLevel) pool(mTableLevel)
    /// indices, x fastest; trusted only while mTableGeneration == mGeneration.
    static constexpr int kTableDepth = 5;    ///< at most 2^15 entries (128 KiB)
    static constexpr int kTableMinRatio = 8; ///< built once the pools hold 8x the table's bytes
    int mTableLevel = 0;                     ///< 0: this tree never has a table (top < 5)
    std::vector<std::uint32_t> mTable;
    std::uint64_t mTableGeneration = 0;
};

template <class F> void Octree::forEachVoxel(F&& fn) const
{
    forEachLeaf([&](const Node& n) {
        const Box& b = n.bounds;
        for (std::int64_t z = b.min.z; z <= b.max.z; ++z)
            for (std::int64_t y = b.min.y; y <= b.max.y; ++y)
                for (std::int64_t x = b.min.x; x <= b.max.x; ++x)
                    fn(x, y, z);
    });
}

} // namespace voxtree
