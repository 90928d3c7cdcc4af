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
// capacity and index of their block of stored children); the 4x4x4 voxels
// under a level-2 node are one 64-bit mask (a brick). Only partial children
// are stored, contiguously and in child order, in per-level NodePools; full
// children are a bit in the parent. A tree with fewer than 3 levels is
// stored as a 3-level one whose grid is clipped.
//
// Capacity slack: a children block may hold more words than stored
// children. Bulk builds (pack: box fills, merges, fromSortedBricks, decode,
// copies, compact) make blocks exact; a point edit that outgrows its block
// moves it to one of 1, 2, 4 or 8 words (grownCapacity), so most inserts
// shift the later siblings in place instead, and a removal moves the block
// only when more than 3 words per child would remain (shrinks). So the
// slack depends on the history of edits, and a block never has more than
// 3 words per stored child; bytes() does not count it (it is a function of the voxel set),
// capacityBytes() does.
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
#include <memory>
#include <span>
#include <vector>

namespace voxtree {

class Octree {
public:
    /// @throw Error(InvalidArgument) unless kMinLevels <= levels <= kMaxLevels.
    explicit Octree(int levels);
    Octree(const Octree& other);
    Octree& operator=(const Octree& other);
    Octree(Octree&& other) noexcept;
    /// Cursors of either tree notice the move.
    Octree& operator=(Octree&& other) noexcept;

    /// Storage level of the 64-bit bricks (4x4x4 voxels, brickBit order).
    static constexpr int kBrickLevel = 2;

    int levels() const { return mLevels; }
    /// Voxels per axis: 2^levels.
    std::int64_t size() const { return nodeSize(mLevels); }
    Box bounds() const { return {{0, 0, 0}, {size() - 1, size() - 1, size() - 1}}; }
    bool inBounds(std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        return ((std::uint64_t(x) | std::uint64_t(y) | std::uint64_t(z)) & mOutside) == 0;
    }

    /// False outside the grid: nothing is solid there.
    bool isSolid(std::int64_t x, std::int64_t y, std::int64_t z) const;
    /// @throw Error(OutOfRange) when (x, y, z) is outside the grid; the tree is unchanged.
    void setSolid(std::int64_t x, std::int64_t y, std::int64_t z, bool solid);

    /// Remembers where the last access ended so that nearby accesses cost
    /// a few instructions (like OpenVDB's ValueAccessor): the node that
    /// answered it (a partial brick, or the largest uniform node the storage
    /// holds), the path from the root to it, so that a descent resumes from
    /// the deepest shared node, and, once the cursor has needed more than
    /// kArmAfter descents, a direct-mapped cache of the kCacheSize bricks it
    /// reached last (64 KiB, allocated then), so that a scan alternating
    /// between many places (the two sides of a shell, the 32 bricks of a
    /// row) finds them again in one step, and beside it one of the
    /// kRecordCacheSize level-3 records it passed (32 KiB), so that a
    /// descent to a brick not cached yet (a first visit, or a brick to
    /// create) under a level-3 node seen before starts there, one step above
    /// the brick (and a point edit there that creates the brick, edits
    /// it in place, or fills or empties it while the level-3 node stays
    /// partial, takes a lean path: setSolidUnderRecord). Simulated on
    /// the shell's insert order, 2048 entries miss 53k times per pass
    /// (44.7k first visits of a level-3 node), 1024 missed 62k. A third
    /// cache holds kNode4CacheSize level-4 nodes its edits passed (16 KiB),
    /// so that an edit that must create a level-3 node, or that the record
    /// cache missed, starts at its parent (by a lean path:
    /// setSolidUnderNode4); an edit creates all the voxel's missing nodes
    /// as one chain (createChain). Any structural edit made without
    /// this cursor invalidates all of it, which the cursor notices and
    /// recovers from by itself; its own edits keep it current. Use one
    /// cursor per thread. Copies start without the brick cache.
    class Cursor {
    public:
        Cursor() = default;
        Cursor(const Cursor& other) { *this = other; }
        Cursor& operator=(const Cursor& other);
        Cursor(Cursor&&) noexcept = default;
        Cursor& operator=(Cursor&&) noexcept = default;
        ~Cursor() = default;

        static constexpr int kCacheBits = 12;
        static constexpr std::size_t kCacheSize = std::size_t{1} << kCacheBits;
        static constexpr std::uint32_t kArmAfter = 64;
        static constexpr int kRecordCacheBits = 11;
        static constexpr std::size_t kRecordCacheSize = std::size_t{1} << kRecordCacheBits;
        static constexpr int kNode4CacheBits = 10;
        static constexpr std::size_t kNode4CacheSize = std::size_t{1} << kNode4CacheBits;

    private:
        friend class Octree;
        const Octree* mTree = nullptr;
        std::uint64_t mGeneration = ~std::uint64_t{0};
        /// The node the last access ended in: the voxels v with ((v ^ mNode)
        /// >> mNodeLevel) == 0 on every axis (64-bit, so no coordinate out
        /// of the grid ever matches), i.e. ((v ^ mNode) & mNodeMask) == 0
        /// (mNodeMask == ~0 << mNodeLevel). mNodeWord is its brick in pool(2), or
        /// kAllSolid / kNoneSolid for a uniform node (then mNodeLevel >= 2
        /// is its level); mNodeBrick is the same brick, writable, or null
        /// when the node is uniform or the grid is smaller than a brick.
        /// mNodeX == ~0: no node.
        std::uint64_t mNodeX = ~std::uint64_t{0}, mNodeY = ~std::uint64_t{0}, mNodeZ = ~std::uint64_t{0};
        int mNodeLevel = kBrickLevel;
        std::uint64_t mNodeMask = ~std::uint64_t{0} << kBrickLevel;
        const std::uint64_t* mNodeWord = &kNoneSolid;
        std::uint64_t* mNodeBrick = nullptr;
        /// The path: mIdx[mValid..mKnown] are the stored ancestors of (mX,
        /// mY, mZ), the voxel of the last descent: mValid is the lowest,
        /// mKnown the highest (below mTop when the descent started from the
        /// tree's node table instead of the root).
        std::uint32_t mX = 0, mY = 0, mZ = 0;
        int mValid = 0;
        int mKnown = 0;
        std::array<std::uint32_t, kMaxLevels + 3> mIdx{};
        /// The brick cache: entry brickEntry(brickKey(..)) holds what this
        /// cursor found at a brick it reached: key brickKey() and in value
        /// the address of the brick's word in pool(2) (so a hit costs one
        /// load more, not an index and the pool's base), or key brickKey() |
        /// kUniformKey and in value stamp << 32 | solid << 5 | level for the
        /// uniform node of that level holding the brick (kNoBrick: nothing),
        /// so that a brick lookup is one key comparison. The addresses stay
        /// true while the generation does: a pool that grows under a point
        /// edit moves its words, so ensureHeadroom bumps the generation then
        /// and rebases the editing cursor's brick entries (rebaseBricks).
        /// Valid under mGeneration like the path. The cursor's own
        /// structural edits re-point the entries of the bricks they moved
        /// (and drop those of the bricks they removed) in the level-3 node
        /// around the edit (refreshBricksNear), and retire every
        /// uniform entry (only entries with stamp == mUniformStamp are
        /// uniform nodes the storage holds now).
        /// mCache is mCacheStore once armed, else null (a reset disarms it;
        /// it is cleared when armed again).
        /// One entry is 16 bytes, so that a lookup touches one cache line.
        struct CacheEntry {
            std::uint64_t key;
            std::uint64_t value;
        };
        /// An entry of the record and node4 caches below: a node's key and
        /// its pool index.
        struct NodeEntry {
            std::uint64_t key;
            std::uint32_t idx;
            std::uint32_t unused;
        };
        /// record[recordSlot(..)] holds recordKey() (or kNoBrick) of a
        /// level-3 node under the root that this cursor passed, and in idx
        /// its pool(3) index. Valid under mGeneration like
        /// the path; the cursor's own edits that move or drop level-3
        /// records (in the children block of one level-4 node) re-point the
        /// entries of the records that moved and drop those of the records
        /// that vanished (refreshNodesNear).
        /// node4[node4Slot(..)] likewise holds a level-4 node under the
        /// root that this cursor's edits passed (point edits only: queries
        /// neither fill nor ask it), so that an edit whose level-3 node the
        /// record cache misses (a level-3 node to create) starts one step
        /// above it. The cursor's own edits that move or drop level-4
        /// records (in the children block of one level-5 node) re-point or
        /// drop their entries (refreshNode4Near).
        struct BrickCache {
            std::array<CacheEntry, kCacheSize> entry;
            std::array<NodeEntry, kRecordCacheSize> record;
            std::array<NodeEntry, kNode4CacheSize> node4;
        };
        std::uint32_t mUniformStamp = 0;
        std::unique_ptr<BrickCache> mCacheStore;
        BrickCache* mCache = nullptr;
        /// mCache while the cursor stands on a partial brick, else null: the
        /// hint that the cache is worth asking first (isSolidAt).
        BrickCache* mCacheFirst = nullptr;
        std::uint32_t mDescents = 0; ///< descents since the last reset, until the cache is armed
    };
    bool isSolid(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        return isSolidAt<false>(cursor, x, y, z);
    }
    void setSolid(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z, bool solid)
    {
        // Fast paths, inline, as in isSolidAt: a partial brick the cache
        // holds, or the brick the cursor stands on, that stays partial. All
        // in 64 bits (see isSolidAt); the brick bit from the packed voxel.
        if (cursor.mGeneration == mGeneration) {
            const auto ox = std::uint64_t(x), oy = std::uint64_t(y), oz = std::uint64_t(z);
            const bool inside = ((ox | oy | oz) & mOutside) == 0;
            const std::uint64_t packed = packedVoxel(ox, oy, oz); // exact inside only
            const std::uint64_t key = packed & kBrickKeyMask;
            std::uint64_t* w;
            if (inside && cursor.mCache && brickEntry(*cursor.mCache, key).key == key) {
                w = brickOf(brickEntry(*cursor.mCache, key));
            } else if ((((ox ^ cursor.mNodeX) | (oy ^ cursor.mNodeY) | (oz ^ cursor.mNodeZ)) >> kBrickLevel) == 0 &&
                       cursor.mNodeBrick) {
                w = cursor.mNodeBrick;
            } else {
                setSolidSlow(cursor, x, y, z, solid);
                return;
            }
            const std::uint64_t m = std::uint64_t{1} << packedBrickBit(packed);
            const std::uint64_t before = *w, after = solid ? (before | m) : (before & ~m);
            if (after == before)
                return;
            if (after != 0 && after != ~std::uint64_t{0}) { // no collapse or prune: stays a partial brick
                *w = after;
                mSolid = solid ? mSolid + 1 : mSolid - 1;
                return;
            }
            setSolidSlow(cursor, x, y, z, solid); // the brick fills or empties
            return;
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
        const bool solid = isSolidAt<true>(cursor, x, y, z);
        // isSolid left the cursor on the node that answered: a partial brick
        // (the voxel is known alone) or a uniform node.
        return {solid, onUniformNode(cursor) ? cursor.mNodeLevel : 0};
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
        // always partial.) Otherwise the cursor stands on the voxel's brick.
        if (p.level >= kBrickLevel)
            return p.solid ? ~std::uint64_t{0} : 0;
        return *cursor.mNodeWord;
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

    /// Sets every voxel of `voxels` solid (repeats allowed, any order): the
    /// batch form of setSolid for many scattered voxels (a point cloud).
    /// Sorts their Morton keys (radix sort), builds the bricks bottom-up as
    /// fromSortedBricks does and merges them in, so the result is == to the
    /// tree setSolid gives voxel by voxel; extra memory about 32 bytes per
    /// voxel while it runs. Cursors of this tree start over afterwards.
    /// @throw Error(OutOfRange) naming the first voxel outside the grid, and
    /// Error(Budget) as fromSortedBricks and merge do; the tree is unchanged.
    void setSolid(std::span<const Index3> voxels);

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

    /// Bytes of the records and bricks stored (root included): the logical
    /// size, a function of the voxel set alone (blocks' slack not counted).
    std::size_t bytes() const { return mStoredWords * sizeof(std::uint64_t); }
    /// Bytes of the blocks the node pools hand out to this tree: bytes()
    /// plus the blocks' capacity slack (see the class comment), which
    /// depends on the order of edits; compact() makes it equal to bytes().
    std::size_t capacityBytes() const;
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
    /// Words of the children block (bits 16-19): at least the stored
    /// children, at most NodePool::kMaxBlock; 0 when none are stored.
    static constexpr unsigned capacityOf(std::uint64_t r) { return unsigned((r >> 16) & 0xFu); }
    static constexpr std::uint64_t makeRecord(unsigned childMask, unsigned fullMask, std::uint32_t first,
                                              unsigned capacity)
    {
        return std::uint64_t(childMask) | (std::uint64_t(fullMask) << 8) | (std::uint64_t(capacity) << 16) |
               (std::uint64_t(first) << 32);
    }
    /// The capacity a point edit gives a block that must hold n children:
    /// n rounded up to 1, 2, 4 or 8, so a block grows by doubling and most
    /// inserts fit in place.
    /// (By table: the comparisons were two branches that mispredict, as n
    /// varies from one block to the next.)
    static constexpr unsigned grownCapacity(unsigned n) { return kGrownCapacity[n & 15u]; }
    static constexpr std::array<std::uint8_t, 16> kGrownCapacity{0, 1, 2, 4, 4, 8, 8, 8, 8};
    /// Whether a point removal leaving n children (n >= 1) in a block of
    /// `capacity` words moves them to a block of grownCapacity(n): when
    /// more than 3 words per child would remain, so capacity <= 3 n always,
    /// and an insert and a removal repeated at one count never both move.
    static constexpr bool shrinks(unsigned n, unsigned capacity) { return capacity > 3 * n; }
    /// The block of n words at `first` (of `capacity` words) in pool p
    /// without its word of rank `rank`: in place, the later words shifting
    /// down, unless that empties it (released: first and capacity 0) or it
    /// shrinks (moved to a new block of grownCapacity(n - 1) words). Updates
    /// first and capacity; the block moved iff first changed.
    static void removeFromBlock(NodePool& p, std::uint32_t& first, unsigned& capacity, unsigned n, unsigned rank);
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

    /// The words a uniform node reads as (Cursor::mNodeWord).
    static constexpr std::uint64_t kAllSolid = ~std::uint64_t{0};
    static constexpr std::uint64_t kNoneSolid = 0;
    static bool onUniformNode(const Cursor& c) { return c.mNodeWord == &kAllSolid || c.mNodeWord == &kNoneSolid; }

    /// Key of the brick holding (x, y, z) (inside the grid) in the cursor's
    /// brick cache: the coordinates x | y << 21 | z << 42 with the two low
    /// bits of each cleared (brick coordinates bx << 2 | by << 23 | bz << 44;
    /// 21 bits per axis for the deepest tree; bit 63 clear). Two shifts,
    /// two ors and an and (the former bx | by << 20 | bz << 40 took three
    /// more shifts).
    static constexpr std::uint64_t kBrickKeyMask =
        ((std::uint64_t{1} << 21) - 4) * (1 | std::uint64_t{1} << 21 | std::uint64_t{1} << 42);
    static constexpr std::uint64_t brickKey(std::uint64_t x, std::uint64_t y, std::uint64_t z)
    {
        return packedVoxel(x, y, z) & kBrickKeyMask;
    }
    /// The voxel as brickKey packs it, before the mask: x | y << 21 | z << 42
    /// (exact inside the grid: 21 bits per axis).
    static constexpr std::uint64_t packedVoxel(std::uint64_t x, std::uint64_t y, std::uint64_t z)
    {
        return x | (y << 21) | (z << 42);
    }
    static_assert(kMaxLevels <= 21, "brick keys hold 21 bits per axis");
    /// brickBit of a packed voxel inside the grid: its three 2-bit fields
    /// (bits 0-1, 21-22, 42-43) moved by one multiply to bits 58-59, 60-61
    /// and 62-63 (the other products land below bit 43 or above bit 63,
    /// with no carry into bit 58), so an and, a multiply and a shift
    /// instead of three ands, two shifts and two ors.
    static constexpr std::uint64_t kBrickBitFields = 3 | std::uint64_t{3} << 21 | std::uint64_t{3} << 42;
    static constexpr std::uint64_t kBrickBitGather =
        std::uint64_t{1} << 58 | std::uint64_t{1} << 39 | std::uint64_t{1} << 20;
    static constexpr unsigned packedBrickBit(std::uint64_t packed)
    {
        return unsigned(((packed & kBrickBitFields) * kBrickBitGather) >> 58);
    }
    static constexpr bool packedBrickBitsAgree()
    {
        for (std::uint32_t high : {0u, 4u, (1u << 21) - 4})
            for (unsigned bit = 0; bit < 64; ++bit) {
                const std::uint32_t x = high | (bit & 3u), y = (high ^ 8u) | ((bit >> 2) & 3u), z = high | (bit >> 4);
                if (packedBrickBit(packedVoxel(x, y, z)) != bit || brickBit(x, y, z) != bit)
                    return false;
            }
        return true;
    } // (asserted in Octree.cpp, where the class is complete)
    /// Entry of the brick of key brickKey(..) in the cache: slot bx + by << 6
    /// + bz << 3 in the low 12 bits (mod 4096; the brick coordinates' high
    /// bits folded in, and a carry from them), so bricks next to each other
    /// along x share cache lines of entries, and no two bricks of an aligned
    /// 64 x 64 plane of one z share an entry (but for that carry: 3 of 2000
    /// random planes sampled). Simulated on the scan orders, a cache of 4096
    /// entries misses 210.8k times per pass over the shell (172k of them
    /// first visits) and only on first visits over the blocks (32768); the
    /// former slot bx ^ by << 6 ^ bz << 3 (3 shifts, 2 xors, an and) missed
    /// 210.5k and 32768 times, bx ^ by << 4 ^ bz << 8 214k and 125k (the
    /// block's rows of 32 bricks collided). Computed as the entry's byte
    /// offset (slot * 16) from the key by one multiply, a shift and an and:
    /// kBrickSlotMultiplier moves bx (key bits 2-20) to bit 48, by (23-41)
    /// to bit 54 and bz (44-62) to bit 51, where the sum's bits 48-59 are
    /// the slot (the other partial products land below bit 48, adding at
    /// most the carry, or above bit 63).
    static constexpr std::uint64_t kBrickSlotMultiplier =
        std::uint64_t{1} << 46 | std::uint64_t{1} << 31 | std::uint64_t{1} << 7;
    static constexpr std::size_t brickOffset(std::uint64_t key)
    {
        static_assert(sizeof(Cursor::CacheEntry) == 16 && Cursor::kCacheBits == 12);
        return std::size_t((key * kBrickSlotMultiplier) >> 44) & ((Cursor::kCacheSize - 1) << 4);
    }
    static Cursor::CacheEntry& brickEntry(Cursor::BrickCache& cache, std::uint64_t key)
    {
        return *reinterpret_cast<Cursor::CacheEntry*>(reinterpret_cast<char*>(cache.entry.data()) + brickOffset(key));
    }
    static const Cursor::CacheEntry& brickEntry(const Cursor::BrickCache& cache, std::uint64_t key)
    {
        return *reinterpret_cast<const Cursor::CacheEntry*>(reinterpret_cast<const char*>(cache.entry.data()) +
                                                            brickOffset(key));
    }
    /// brickKey offsets of the 8 bricks of a level-3 node from its child 0's
    /// (bit 2 of each axis' field).
    static constexpr std::array<std::uint64_t, 8> kSiblingKeys = [] {
        std::array<std::uint64_t, 8> k{};
        for (unsigned i = 0; i < 8; ++i)
            k[i] = std::uint64_t(i & 1u) << 2 | std::uint64_t((i >> 1) & 1u) << 23 | std::uint64_t(i >> 2) << 44;
        return k;
    }();
    /// Key and entry of the node of `kLevel` holding (x, y, z) in a cache
    /// of kSize entries of the cursor (Cursor::BrickCache::record, node4).
    template <int kLevel> static constexpr std::uint64_t nodeKey(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return std::uint64_t(x >> kLevel) | (std::uint64_t(y >> kLevel) << 20) | (std::uint64_t(z >> kLevel) << 40);
    }
    template <int kLevel, std::size_t kSize>
    static constexpr std::size_t nodeSlot(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return ((x >> kLevel) ^ ((y >> kLevel) * 0x9E37u) ^ ((z >> kLevel) * 0x85EBu)) & (kSize - 1);
    }
    /// Level of the records the record cache holds (below the root only).
    static constexpr int kRecordLevel = 3;
    static constexpr std::uint64_t recordKey(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return nodeKey<kRecordLevel>(x, y, z);
    }
    static constexpr std::size_t recordSlot(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return nodeSlot<kRecordLevel, Cursor::kRecordCacheSize>(x, y, z);
    }
    /// Level of the records the node4 cache holds (below the root only).
    /// Simulated on the shell's insert order, 1024 entries find the
    /// level-4 node of 39.3k of the 53.1k edits per pass that miss the
    /// record cache (41.6k at most: 11.5k create their level-4 node).
    static constexpr int kNode4Level = 4;
    static constexpr std::uint64_t node4Key(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return nodeKey<kNode4Level>(x, y, z);
    }
    static constexpr std::size_t node4Slot(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return nodeSlot<kNode4Level, Cursor::kNode4CacheSize>(x, y, z);
    }
    static constexpr std::uint64_t kNoBrick = ~std::uint64_t{0};
    /// Set in the keys of uniform entries (never in a brickKey, never alone).
    static constexpr std::uint64_t kUniformKey = std::uint64_t{1} << 63;
    /// isSolid's inline fast paths; with kStand, the cursor is left on the
    /// node that answered (probe reads it), else the cursor's node may stay
    /// where it was when a partial brick of the cache answers.
    template <bool kStand> bool isSolidAt(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        // (Generations are unique across all trees, so they also tell
        // whether the cursor was last used on this tree.)
        if (cursor.mGeneration == mGeneration) {
            // All in 64 bits: the coordinates are compared as given, and
            // once inBounds they fit the 32-bit forms the storage uses.
            const auto ox = std::uint64_t(x), oy = std::uint64_t(y), oz = std::uint64_t(z);
            const unsigned bit = unsigned((ox & 3u) | ((oy & 3u) << 2) | ((oz & 3u) << 4)); // brickBit
            // While the cursor stands on a partial brick (scans of surfaces,
            // where consecutive voxels alternate between bricks), the cache
            // answers first: one well-predicted test instead of a node test
            // that fails every other voxel.
            if (cursor.mCacheFirst && ((ox | oy | oz) & mOutside) == 0) {
                const std::uint64_t key = brickKey(ox, oy, oz);
                const Cursor::CacheEntry& e = brickEntry(*cursor.mCacheFirst, key);
                if (e.key == key) {
                    std::uint64_t* w = brickOf(e);
                    if constexpr (kStand)
                        standOnBrick(cursor, x, y, z, w);
                    return (*w >> bit) & 1u;
                }
            }
            // The node the last access ended in (a partial brick or a
            // uniform node), then a brick or uniform node of the cache.
            const std::uint64_t diff = (ox ^ cursor.mNodeX) | (oy ^ cursor.mNodeY) | (oz ^ cursor.mNodeZ);
            if ((diff & cursor.mNodeMask) == 0)
                return (*cursor.mNodeWord >> bit) & 1u;
            if (cursor.mCache && inBounds(x, y, z))
                if (const std::uint64_t* w = cachedNode(cursor, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)))
                    return (*w >> bit) & 1u;
        }
        return isSolidSlow(cursor, x, y, z);
    }
    /// When the cursor's armed cache holds the brick of (x, y, z) (inside
    /// the grid), or a current uniform node holding it: makes that the
    /// cursor's node and returns its word; else null.
    const std::uint64_t* cachedNode(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
    {
        const Cursor::CacheEntry& e = brickEntry(*c.mCache, brickKey(x, y, z));
        const std::uint64_t key = brickKey(x, y, z);
        if (e.key == key)
            return standOnBrick(c, x, y, z, brickOf(e));
        if (e.key != (key | kUniformKey) || (e.value >> 32) != c.mUniformStamp)
            return nullptr;
        standOnUniform(c, x, y, z, int(e.value & 31u), (e.value & 32u) != 0, false);
        return c.mNodeWord;
    }
    static void forgetUniforms(Cursor& c);
    /// The brick a brick entry of the cache names, and the value naming w.
    static std::uint64_t* brickOf(const Cursor::CacheEntry& e)
    {
        return reinterpret_cast<std::uint64_t*>(std::uintptr_t(e.value));
    }
    static std::uint64_t brickValue(const std::uint64_t* w)
    {
        return std::uint64_t(reinterpret_cast<std::uintptr_t>(w));
    }
    /// After pool(2)'s words moved from oldBase: re-points the cursor's
    /// brick entries (and its brick) at the same indices from the new base.
    void rebaseBricks(Cursor& c, const std::uint64_t* oldBase) const;
    /// Makes brick w, holding (x, y, z), the cursor's node; returns w.
    static std::uint64_t* standOnBrick(Cursor& c, std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t* w)
    {
        c.mNodeX = std::uint64_t(x);
        c.mNodeY = std::uint64_t(y);
        c.mNodeZ = std::uint64_t(z);
        c.mNodeLevel = kBrickLevel;
        c.mNodeMask = ~std::uint64_t{0} << kBrickLevel;
        c.mNodeWord = w;
        c.mNodeBrick = w;
        c.mCacheFirst = c.mCache;
        return w;
    }
    void standOnSlowBrick(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t idx) const;
    static void standOnUniform(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, int level, bool solid,
                               bool remember)
    {
        c.mNodeX = x;
        c.mNodeY = y;
        c.mNodeZ = z;
        c.mNodeLevel = level;
        c.mNodeMask = ~std::uint64_t{0} << level;
        c.mNodeWord = solid ? &kAllSolid : &kNoneSolid;
        c.mNodeBrick = nullptr;
        c.mCacheFirst = nullptr;
        if (remember && c.mCache) {
            Cursor::CacheEntry& e = brickEntry(*c.mCache, brickKey(x, y, z));
            e.key = brickKey(x, y, z) | kUniformKey;
            e.value = std::uint64_t(c.mUniformStamp) << 32 | (solid ? 32u : 0u) | std::uint32_t(level);
        }
    }
    void refreshBricksNear(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    /// As refreshBricksNear, one level up (level-3 records in the level-4
    /// node around (x, y, z), the children mMovedRecords names) and two
    /// (level-4 records, mMovedNodes4).
    template <int kLevel>
    void refreshNodesNear(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, unsigned moved) const;
    /// Enters the cursor's level-3 node (c.mIdx[3], on its path) in its record cache.
    void rememberRecord(Cursor& c) const
    {
        if (c.mCache && mTop > kRecordLevel && c.mValid <= kRecordLevel) {
            Cursor::NodeEntry& e = c.mCache->record[recordSlot(c.mX, c.mY, c.mZ)];
            e.key = recordKey(c.mX, c.mY, c.mZ);
            e.idx = c.mIdx[std::size_t(kRecordLevel)];
        }
    }
    /// Enters the cursor's level-4 node (c.mIdx[4], when on its known path) in its node4 cache.
    void rememberNode4(Cursor& c) const
    {
        if (c.mCache && mTop > kNode4Level && c.mValid <= kNode4Level && c.mKnown >= kNode4Level) {
            Cursor::NodeEntry& e = c.mCache->node4[node4Slot(c.mX, c.mY, c.mZ)];
            e.key = node4Key(c.mX, c.mY, c.mZ);
            e.idx = c.mIdx[std::size_t(kNode4Level)];
        }
    }

    NodePool& pool(int level) { return mPools[std::size_t(level)]; }
    const NodePool& pool(int level) const { return mPools[std::size_t(level)]; }
    void prepare(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z) const;
    bool isSolidSlow(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z) const;
    /// Asks setSolidUnderRecord first.
    void setSolidSlow(Cursor& cursor, std::int64_t x, std::int64_t y, std::int64_t z, bool solid);
    /// setSolidSlow's lean path, for a current cursor whose record cache
    /// holds `record`, the level-3 node holding (x, y, z): the voxel's brick
    /// is stored and stays partial (the brick cache missed it), or it fills
    /// or empties and the record stays partial (removeBrickUnderRecord), or
    /// it is absent and `solid` creates it in the record's children block.
    /// Leaves the cursor as setSolidSlow would (on the brick, or on the
    /// uniform level-2 node a filled or emptied brick became, path through
    /// the record) and returns true; returns false, having changed nothing,
    /// in every other case (the record would become full or empty, a full
    /// brick, nothing to clear), which the general path handles.
    bool setSolidUnderRecord(Cursor& cursor, std::uint32_t record, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                             bool solid);
    /// setSolidUnderRecord's case of a stored brick that the edit of (x, y,
    /// z) fills (`fills`) or empties: the brick leaves the record's block
    /// (removeChild's in-place shift or shrink), its bit joins the full mask
    /// when it fills, and the solid count moves by one; false, having changed
    /// nothing, when that would leave the record full or empty.
    bool removeBrickUnderRecord(Cursor& cursor, std::uint32_t record, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                                bool fills);
    /// setSolidSlow's lean path for making (x, y, z) solid under `node4`,
    /// the level-4 node holding it that the cursor's node4 cache names (a
    /// current cursor), when the record cache misses its level-3 node: that
    /// node absent (not full), it creates the node and its brick as
    /// createChain would from level 4; stored, it asks setSolidUnderRecord
    /// on it. Leaves the cursor as setSolidSlow would (on the brick, path
    /// through both nodes, the record in the record cache; uniform entries
    /// forgotten when a node was created). Returns false, having changed
    /// nothing, when the level-3 child is full or setSolidUnderRecord
    /// declines (the general path handles those).
    bool setSolidUnderNode4(Cursor& cursor, std::uint32_t node4, std::uint32_t x, std::uint32_t y, std::uint32_t z);
    /// The caches startDescent asks (ask, a mask), besides the cursor's path
    /// and the node table: the record cache, and (edits only) the node4
    /// cache, where a descent the record cache cannot shorten may start at a
    /// level-4 node. setSolidSlow leaves out the caches it asked already.
    static constexpr unsigned kAskRecord = 1, kAskNode4 = 2;
    int startDescent(Cursor& cursor, std::uint32_t x, std::uint32_t y, std::uint32_t z, unsigned ask) const;
    void extendPath(Cursor& cursor) const;
    std::uint32_t insertChild(const Cursor& cursor, int level, std::uint32_t parent, unsigned child,
                              std::uint64_t word);
    void removeChild(const Cursor& cursor, int level, std::uint32_t parent, unsigned child, bool becomesFull);
    /// Creates the voxel's missing nodes below the stored node `parent` of
    /// `level` (> 2), whose child toward the voxel is absent: the child
    /// goes into the parent's block (insertChild), each node below it into
    /// a new block of one word, the brick last, still empty (the caller
    /// sets the voxel's bit). Sets cursor.mIdx[level - 1 .. 2] and the node
    /// table's entry of a new node at its level; returns the brick's index.
    std::uint32_t createChain(Cursor& cursor, int level, std::uint32_t parent, unsigned child);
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
    /// Reserves room for the next point edits (see the definition). When a
    /// pool had to grow, its words moved: bumps the generation (other
    /// cursors' addresses are stale) and rebases `cursor`'s brick entries.
    void ensureHeadroom(Cursor& cursor);
    [[noreturn]] void overBudget(double neededBytes, const char* what) const;

    Slot rootSlot() const;
    void setRoot(Slot s);
    void unpack(Slot s, int level, std::array<Slot, 8>& kids) const;
    static void unpackFrom(const Octree& tree, Slot s, int level, std::array<Slot, 8>& kids);
    Slot pack(int level, const std::array<Slot, 8>& kids);
    /// Returns the children block of a record at `level` (none: no-op).
    void releaseBlock(std::uint64_t record, int level);
    void releaseSlot(Slot s, int level);
    Slot copySubtree(const Octree& from, Slot s, int level);
    Slot fillRec(Slot node, int level, Index3 origin, const Box& box, bool solid);
    Slot mergeRec(Slot a, const Octree& other, Slot b, int level);
    std::uint64_t countSolid(Slot s, int level) const;
    void visit(Slot s, int level, Index3 origin, int minLevel, const std::function<void(const Node&)>& fn,
               bool leavesOnly) const;
    void recount();

    int mLevels;
    int mTop;               ///< storage level of the root: max(mLevels, 3)
    std::uint64_t mOutside; ///< ~(size() - 1): the bits no coordinate inside the grid has (inBounds)
    std::array<NodePool, kMaxLevels + 1> mPools;
    std::uint64_t mSolid = 0;
    std::size_t mStoredWords = 1; ///< records and bricks stored, root included (bytes())
    /// Set by insertChild / removeChild in a point edit: the children of the
    /// level-3 node around the edit whose bricks moved (a block moved or
    /// shifted) or vanished, so the cursor's cache entries of those bricks
    /// need re-pointing (refreshBricksNear); likewise the level-3 children
    /// of the level-4 node (refreshNodesNear), and the level-4 children of
    /// the level-5 node (mMovedNodes4).
    unsigned mMovedBricks = 0;
    unsigned mMovedRecords = 0;
    unsigned mMovedNodes4 = 0;
    void noteMoved(int level, unsigned children)
    {
        if (level - 1 == kBrickLevel)
            mMovedBricks |= children;
        else if (level - 1 == kRecordLevel)
            mMovedRecords |= children;
        else if (level - 1 == kNode4Level)
            mMovedNodes4 |= children;
    }
    std::size_t mBudget = defaultMemoryBudget();
    int mEditsBeforeHeadroomCheck = 0; ///< structural point edits the pools can still take without growing
    /// Bumped by every structural change; cursors compare it. Drawn from
    /// ranges of kGenerationRange values that the process hands out once
    /// (claimGenerations), so no two trees, not even a copy and its
    /// original, ever share a generation.
    std::uint64_t mGeneration = 0;
    std::uint64_t mGenerationEnd = 0;
    static constexpr std::uint64_t kGenerationRange = std::uint64_t{1} << 20;
    void claimGenerations();
    void bumpGeneration()
    {
        if (++mGeneration == mGenerationEnd)
            claimGenerations();
    }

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
