#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace voxtree {

namespace {

constexpr std::uint64_t kAllBits = ~std::uint64_t{0};

/// Brick bits of the 8 level-1 sub-blocks (2x2x2) of a brick, by child index.
constexpr std::array<std::uint64_t, 8> makeSubBlockMasks()
{
    std::array<std::uint64_t, 8> m{};
    for (unsigned bit = 0; bit < 64; ++bit) {
        const Index3 o = brickBitOffset(bit);
        m[childIndex(std::uint32_t(o.x), std::uint32_t(o.y), std::uint32_t(o.z), 1)] |= std::uint64_t{1} << bit;
    }
    return m;
}
constexpr std::array<std::uint64_t, 8> kSubBlock = makeSubBlockMasks();

/// Bits 0..3 set for the offsets lo..hi (clamped to 0..3) of one brick axis.
constexpr unsigned axisBits(std::int64_t lo, std::int64_t hi)
{
    lo = std::max<std::int64_t>(lo, 0);
    hi = std::min<std::int64_t>(hi, 3);
    return lo > hi ? 0u : ((2u << hi) - 1u) & ~((1u << lo) - 1u);
}

/// Bits of the brick at `origin` inside `box`.
constexpr std::uint64_t boxMaskInBrick(const Box& box, Index3 origin)
{
    const unsigned bx = axisBits(box.min.x - origin.x, box.max.x - origin.x);
    const unsigned by = axisBits(box.min.y - origin.y, box.max.y - origin.y);
    const unsigned bz = axisBits(box.min.z - origin.z, box.max.z - origin.z);
    std::uint64_t xs = std::uint64_t(bx) * 0x1111111111111111ull; // every row
    std::uint64_t ys = 0, zs = 0;
    for (unsigned i = 0; i < 4; ++i) {
        if (by & (1u << i))
            ys |= 0x000F000F000F000Full << (4 * i);
        if (bz & (1u << i))
            zs |= 0xFFFFull << (16 * i);
    }
    return xs & ys & zs;
}
static_assert(boxMaskInBrick({{0, 0, 0}, {3, 3, 3}}, {0, 0, 0}) == ~std::uint64_t{0});
static_assert(boxMaskInBrick({{1, 2, 3}, {1, 2, 3}}, {0, 0, 0}) == std::uint64_t{1} << brickBit(1, 2, 3));

[[noreturn]] void throwOutOfRange(std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t size)
{
    throw Error(Error::Kind::OutOfRange, "voxel (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                             std::to_string(z) + ") is outside the grid [0, " + std::to_string(size) +
                                             ") on each axis");
}

/// The next generation range no tree has claimed (Octree::claimGenerations).
std::atomic<std::uint64_t> gNextGenerations{0};

} // namespace

void Octree::claimGenerations()
{
    mGeneration = gNextGenerations.fetch_add(kGenerationRange, std::memory_order_relaxed);
    mGenerationEnd = mGeneration + kGenerationRange;
}

Octree::Octree(int levels)
    : mLevels(levels), mTop(std::max(levels, 3)), mOutside(~((std::uint64_t{1} << (levels & 63)) - 1)),
      mTableLevel(mTop >= 5 ? std::max(3, mTop - kTableDepth) : 0)
{
    if (levels < kMinLevels || levels > kMaxLevels)
        throw Error(Error::Kind::InvalidArgument, "an octree has " + std::to_string(kMinLevels) + " to " +
                                                      std::to_string(kMaxLevels) + " levels, not " +
                                                      std::to_string(levels));
    claimGenerations();
    const std::uint32_t root = pool(mTop).allocate(1);
    VOXTREE_ASSERT(root == 0);
    pool(mTop)[root] = 0;
}

// ------------------------------------------------------------------ budget

std::size_t Octree::defaultMemoryBudget()
{
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || pageSize <= 0)
        return std::size_t{8} << 30;
    return std::size_t(pages) / 4 * 3 * std::size_t(pageSize);
}

void Octree::overBudget(double neededBytes, const char* what) const
{
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "%s would need about %.3g GiB of octree nodes on top of the %.3g GiB in use, over the memory "
                  "budget of %.3g GiB; use a smaller region, coarser voxels, or box corners on multiples of a "
                  "large power of two",
                  what, neededBytes / double(1 << 30), double(reservedBytes()) / double(1 << 30),
                  double(mBudget) / double(1 << 30));
    throw Error(Error::Kind::Budget, msg);
}

void Octree::ensureHeadroom(Cursor& c)
{
    // One point edit changes at most one block per level, of at most 8
    // words. Make sure every pool can take the next kBatch such edits without
    // reallocating, so no edit can fail half-way; then skip the check until
    // they are used up. Near the budget, fall back to one edit at a time.
    constexpr int kBatch = 64;
    if (mEditsBeforeHeadroomCheck-- > 0)
        return;
    for (int batch : {kBatch, 1}) {
        std::size_t extra = 0;
        for (int level = 2; level <= mTop; ++level) {
            const NodePool& p = pool(level);
            const std::size_t want = p.sizeWords() + std::size_t(batch) * NodePool::kMaxBlock;
            if (want > p.capacityWords())
                extra += (NodePool::reservedWords(std::max(want, p.capacityWords() * 2)) - p.capacityWords()) *
                         sizeof(std::uint64_t);
        }
        if (reservedBytes() + extra > mBudget) {
            if (batch == 1)
                overBudget(double(extra), "this edit");
            continue;
        }
        const std::uint64_t* const bricks = pool(kBrickLevel).data();
        bool moved = false;
        for (int level = 2; level <= mTop; ++level) {
            NodePool& p = pool(level);
            const std::size_t want = p.sizeWords() + std::size_t(batch) * NodePool::kMaxBlock;
            if (want > p.capacityWords()) {
                moved = true; // before reserve, which may throw after moving the words
                const bool fresh = tableFresh();
                bumpGeneration(); // every cursor's addresses of bricks and of its brick are stale
                if (fresh)
                    mTableGeneration = mGeneration; // the table holds indices
                p.reserve(std::max(want, p.capacityWords() * 2));
            }
        }
        if (moved && bricks != pool(kBrickLevel).data())
            rebaseBricks(c, bricks); // the editing cursor keeps its cache
        mEditsBeforeHeadroomCheck = batch - 1;
        refreshTable();
        return;
    }
}

double Octree::estimateFillBytes(const Box& box) const
{
    if (box.empty())
        return 0;
    double words = 0;
    for (int level = 2; level <= mTop; ++level) {
        double touched = 1, inside = 1;
        for (int a = 0; a < 3; ++a) {
            const std::int64_t lo = a == 0 ? box.min.x : a == 1 ? box.min.y : box.min.z;
            const std::int64_t hi = a == 0 ? box.max.x : a == 1 ? box.max.y : box.max.z;
            const std::int64_t s = nodeSize(level);
            touched *= double((hi >> level) - (lo >> level) + 1);
            inside *= double(std::max<std::int64_t>(0, (hi + 1) / s - (lo + s - 1) / s));
        }
        words += touched - inside;
    }
    return words * sizeof(std::uint64_t);
}

// Copies get pools without spare capacity, so their headroom is rechecked.
Octree::Octree(const Octree& o)
    : mLevels(o.mLevels), mTop(o.mTop), mOutside(o.mOutside), mPools(o.mPools), mSolid(o.mSolid),
      mStoredWords(o.mStoredWords), mBudget(o.mBudget), mEditsBeforeHeadroomCheck(0), mTableLevel(o.mTableLevel),
      mTable(o.mTable)
{
    claimGenerations();
    mTableGeneration = o.tableFresh() ? mGeneration : mGeneration - 1;
}

Octree::Octree(Octree&& o) noexcept
    : mLevels(o.mLevels), mTop(o.mTop), mOutside(o.mOutside), mPools(std::move(o.mPools)), mSolid(o.mSolid),
      mStoredWords(o.mStoredWords), mBudget(o.mBudget), mEditsBeforeHeadroomCheck(o.mEditsBeforeHeadroomCheck),
      mGeneration(o.mGeneration), mGenerationEnd(o.mGenerationEnd), mTableLevel(o.mTableLevel),
      mTable(std::move(o.mTable)), mTableGeneration(o.mTableGeneration)
{
    o.claimGenerations(); // the moved-from tree never shares a generation with this one
}

Octree& Octree::operator=(Octree&& o) noexcept
{
    if (this != &o) {
        // This tree continues o's generations, and o claims new ones:
        // cursors of either tree notice the move.
        const bool fresh = o.tableFresh();
        mLevels = o.mLevels;
        mTop = o.mTop;
        mOutside = o.mOutside;
        mPools = std::move(o.mPools);
        mSolid = o.mSolid;
        mStoredWords = o.mStoredWords;
        mBudget = o.mBudget;
        mEditsBeforeHeadroomCheck = o.mEditsBeforeHeadroomCheck;
        mTableLevel = o.mTableLevel;
        mTable = std::move(o.mTable);
        mGeneration = o.mGeneration;
        mGenerationEnd = o.mGenerationEnd;
        bumpGeneration();
        mTableGeneration = fresh ? mGeneration : mGeneration - 1;
        o.claimGenerations();
    }
    return *this;
}

Octree& Octree::operator=(const Octree& o)
{
    if (this != &o)
        *this = Octree(o); // new generations: cursors into the old contents do not trust their paths
    return *this;
}

// ---------------------------------------------------------------- point edits

Octree::Cursor& Octree::Cursor::operator=(const Cursor& other)
{
    if (this != &other) {
        mTree = other.mTree;
        mGeneration = other.mGeneration;
        mNodeX = other.mNodeX;
        mNodeY = other.mNodeY;
        mNodeZ = other.mNodeZ;
        mNodeLevel = other.mNodeLevel;
        mNodeMask = other.mNodeMask;
        mNodeWord = other.mNodeWord;
        mNodeBrick = other.mNodeBrick;
        mX = other.mX;
        mY = other.mY;
        mZ = other.mZ;
        mValid = other.mValid;
        mKnown = other.mKnown;
        mIdx = other.mIdx;
        mCache = nullptr; // the copy keeps its own storage, disarmed
        mCacheFirst = nullptr;
        mDescents = 0;
    }
    return *this;
}

void Octree::prepare(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
{
    if (c.mTree != this || c.mGeneration != mGeneration) {
        c.mTree = this;
        c.mGeneration = mGeneration;
        c.mValid = mTop;
        c.mKnown = mTop;
        c.mIdx[std::size_t(mTop)] = 0;
        c.mCache = nullptr;
        c.mCacheFirst = nullptr;
        c.mDescents = 0;
    } else {
        const std::uint32_t diff = (x ^ c.mX) | (y ^ c.mY) | (z ^ c.mZ);
        c.mValid = std::max(c.mValid, int(std::bit_width(diff)));
    }
    c.mX = x;
    c.mY = y;
    c.mZ = z;
    c.mNodeX = ~std::uint64_t{0}; // until the descent ends in a node
    if (!c.mCache && ++c.mDescents >= Cursor::kArmAfter && mLevels >= kBrickLevel) {
        if (!c.mCacheStore)
            c.mCacheStore = std::make_unique<Cursor::BrickCache>();
        c.mCacheStore->entry.fill({kNoBrick, 0});
        c.mCacheStore->record.fill({kNoBrick, 0, 0});
        c.mCacheStore->node4.fill({kNoBrick, 0, 0});
        c.mCache = c.mCacheStore.get();
        c.mUniformStamp = 0;
    }
}

void Octree::standOnSlowBrick(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t idx) const
{
    std::uint64_t* w = const_cast<std::uint64_t*>(pool(kBrickLevel).data()) + idx;
    standOnBrick(c, x, y, z, w);
    if (mLevels < kBrickLevel) {
        c.mNodeBrick = nullptr; // the brick reaches outside the grid: edits take the slow path, which checks
        c.mCacheFirst = nullptr;
    }
    if (c.mCache) {
        Cursor::CacheEntry& e = brickEntry(*c.mCache, brickKey(x, y, z));
        e.key = brickKey(x, y, z);
        e.value = brickValue(w);
    }
}

void Octree::rebaseBricks(Cursor& c, const std::uint64_t* oldBase) const
{
    // (In integers: the old addresses point into freed storage.)
    const std::uint64_t shift = brickValue(pool(kBrickLevel).data()) - brickValue(oldBase);
    if (c.mCache)
        for (Cursor::CacheEntry& e : c.mCache->entry)
            if (e.key != kNoBrick && !(e.key & kUniformKey))
                e.value += shift;
    if (c.mNodeBrick) {
        c.mNodeBrick = reinterpret_cast<std::uint64_t*>(std::uintptr_t(brickValue(c.mNodeBrick) + shift));
        c.mNodeWord = c.mNodeBrick;
    } else if (!onUniformNode(c)) {
        c.mNodeX = ~std::uint64_t{0}; // a brick of a grid smaller than a brick: no node until the next descent
        c.mNodeWord = &kNoneSolid;
    }
}

void Octree::forgetUniforms(Cursor& c)
{
    // Stamps older than the cursor's never match again; when the stamp
    // wraps around, every entry goes (bricks too: they are only missed).
    if (c.mCache && ++c.mUniformStamp == 0)
        c.mCache->entry.fill({kNoBrick, 0});
}

void Octree::refreshBricksNear(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z) const
{
    // Bricks move or vanish only when the children block of their level-3
    // parent is reallocated, and the cursor's edit reallocated at most the
    // one around (x, y, z): re-point the entries of its 8 bricks at their
    // new places, and drop those no longer stored.
    if (!c.mCache)
        return;
    static_assert(brickKey(4, 8, 12) == (std::uint64_t{1} << 2 | std::uint64_t{2} << 23 | std::uint64_t{3} << 44));
    static_assert(brickKey(3, 3, 3) == 0 && (brickKey(~0u >> 11, ~0u >> 11, ~0u >> 11) >> 63) == 0);
    static_assert(kSiblingKeys[7] == brickKey(4, 4, 4));
    static_assert(packedBrickBitsAgree());
    static_assert([] { // the cache slot of small brick coordinates (no carry) and of the largest
        for (std::uint32_t b = 0; b < 4096; ++b) {
            const std::uint32_t bx = b & 15u, by = (b >> 4) & 15u, bz = b >> 8;
            if (brickOffset(brickKey(4 * bx, 4 * by, 4 * bz)) != ((bx + (by << 6) + (bz << 3)) & 4095u) << 4)
                return false;
        }
        return brickOffset(brickKey(~0u >> 11, ~0u >> 11, ~0u >> 11)) < Cursor::kCacheSize * 16;
    }());
    // Only the children mMovedBricks names moved or vanished.
    const bool stored = c.mValid <= 3; // the level-3 node is still on the cursor's path
    const std::uint64_t r = stored ? pool(3)[c.mIdx[3]] : 0;
    const unsigned cm = childMaskOf(r);
    const std::uint32_t bx = (x >> 2) & ~1u, by = (y >> 2) & ~1u, bz = (z >> 2) & ~1u;
    for (unsigned moved = mMovedBricks; moved != 0; moved &= moved - 1) {
        const auto i = unsigned(std::countr_zero(moved));
        const std::uint32_t cx = bx | (i & 1u), cy = by | ((i >> 1) & 1u), cz = bz | (i >> 2);
        const std::uint64_t key = brickKey(cx << 2, cy << 2, cz << 2);
        Cursor::CacheEntry& e = brickEntry(*c.mCache, key);
        if (e.key == key) {
            if ((cm >> i) & 1u)
                e.value = brickValue(pool(kBrickLevel).data() + childSlot(r, i));
            else
                e.key = kNoBrick;
        }
    }
}

template <int kLevel>
void Octree::refreshNodesNear(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, unsigned moved) const
{
    // As refreshBricksNear, higher up: records of kLevel move or vanish
    // only with the children block of their parent, and the cursor's edit
    // changed at most the one around (x, y, z).
    static_assert(kLevel == kRecordLevel || kLevel == kNode4Level);
    if (!c.mCache)
        return;
    constexpr int kParent = kLevel + 1;
    const bool stored = c.mValid <= kParent; // the parent is still on the cursor's path
    VOXTREE_ASSERT(!stored || c.mKnown >= kParent);
    const std::uint64_t r = stored ? pool(kParent)[c.mIdx[std::size_t(kParent)]] : 0;
    const unsigned cm = childMaskOf(r);
    const std::uint32_t nx = (x >> kParent) << kParent, ny = (y >> kParent) << kParent, nz = (z >> kParent) << kParent;
    auto& cache = [&]() -> auto&
    {
        if constexpr (kLevel == kRecordLevel)
            return c.mCache->record;
        else
            return c.mCache->node4;
    }
    ();
    constexpr std::size_t kSize = std::tuple_size_v<std::remove_reference_t<decltype(cache)>>;
    for (; moved != 0; moved &= moved - 1) {
        const auto i = unsigned(std::countr_zero(moved));
        const std::uint32_t cx = nx | ((i & 1u) << kLevel), cy = ny | (((i >> 1) & 1u) << kLevel),
                            cz = nz | ((i >> 2) << kLevel);
        Cursor::NodeEntry& e = cache[nodeSlot<kLevel, kSize>(cx, cy, cz)];
        if (e.key == nodeKey<kLevel>(cx, cy, cz)) {
            if ((cm >> i) & 1u)
                e.idx = childSlot(r, i);
            else
                e.key = kNoBrick;
        }
    }
}

int Octree::startDescent(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, unsigned ask) const
{
    // Resume below the deepest shared node; when that is above level 3,
    // the record cache may hold the level-3 node (or, for an edit, the
    // node4 cache the level-4 node), else the table gives the node at its
    // level in one step.
    prepare(c, x, y, z);
    if (c.mValid > kRecordLevel && c.mCache && mTop > kRecordLevel) {
        if (ask & kAskRecord) {
            if (const Cursor::NodeEntry& e = c.mCache->record[recordSlot(x, y, z)]; e.key == recordKey(x, y, z)) {
                c.mIdx[std::size_t(kRecordLevel)] = e.idx;
                c.mValid = c.mKnown = kRecordLevel;
                return kRecordLevel;
            }
        }
        if ((ask & kAskNode4) && c.mValid > kNode4Level && mTop > kNode4Level) {
            if (const Cursor::NodeEntry& e = c.mCache->node4[node4Slot(x, y, z)]; e.key == node4Key(x, y, z)) {
                c.mIdx[std::size_t(kNode4Level)] = e.idx;
                c.mValid = c.mKnown = kNode4Level;
                return kNode4Level;
            }
        }
    }
    if (c.mValid > mTableLevel && tableFresh()) {
        if (const std::uint32_t e = mTable[tableIndex(x, y, z)]; e != NodePool::kNull) {
            c.mIdx[std::size_t(mTableLevel)] = e;
            c.mValid = c.mKnown = mTableLevel;
            return mTableLevel;
        }
    }
    if (c.mValid > c.mKnown) {
        c.mValid = c.mKnown = mTop;
        c.mIdx[std::size_t(mTop)] = 0;
    }
    return c.mValid;
}

void Octree::extendPath(Cursor& c) const
{
    // Fills mIdx above mKnown by a descent from the root: those ancestors
    // are stored, as the node at mKnown is.
    const std::uint64_t key = mortonKey(c.mX, c.mY, c.mZ);
    std::uint32_t idx = 0;
    c.mIdx[std::size_t(mTop)] = 0;
    for (int level = mTop; level > c.mKnown + 1; --level) {
        idx = childSlot(pool(level)[idx], childOfKey(key, level - 1));
        c.mIdx[std::size_t(level - 1)] = idx;
    }
    c.mKnown = mTop;
}

bool Octree::isSolid(std::int64_t x, std::int64_t y, std::int64_t z) const
{
    Cursor c;
    return isSolid(c, x, y, z);
}

void Octree::setSolid(std::int64_t x, std::int64_t y, std::int64_t z, bool solid)
{
    Cursor c;
    setSolid(c, x, y, z, solid);
}

bool Octree::isSolidSlow(Cursor& c, std::int64_t x, std::int64_t y, std::int64_t z) const
{
    if (!inBounds(x, y, z))
        return false;
    // (The inline isSolidAt asked the cursor's caches already.)
    const auto ux = std::uint32_t(x), uy = std::uint32_t(y), uz = std::uint32_t(z);
    const int start = startDescent(c, ux, uy, uz, kAskRecord);
    int level = start;
    std::uint32_t idx = c.mIdx[std::size_t(level)];
    while (level > kBrickLevel) {
        const std::uint64_t r = pool(level)[idx];
        const unsigned child = childIndex(ux, uy, uz, level - 1);
        const bool full = (fullMaskOf(r) >> child) & 1u;
        if (full || !((childMaskOf(r) >> child) & 1u)) {
            c.mValid = level;
            if (start > kRecordLevel)
                rememberRecord(c);
            standOnUniform(c, ux, uy, uz, level - 1, full, true);
            return full;
        }
        idx = childSlot(r, child);
        c.mIdx[std::size_t(--level)] = idx;
    }
    c.mValid = kBrickLevel;
    if (start > kRecordLevel)
        rememberRecord(c);
    standOnSlowBrick(c, ux, uy, uz, idx);
    return (pool(kBrickLevel)[idx] >> brickBit(ux, uy, uz)) & 1u;
}

std::uint32_t Octree::insertChild(const Cursor& c, int level, std::uint32_t parent, unsigned child, std::uint64_t word)
{
    static_assert(grownCapacity(1) == 1 && grownCapacity(2) == 2 && grownCapacity(3) == 4 && grownCapacity(4) == 4 &&
                  grownCapacity(5) == 8 && grownCapacity(6) == 8 && grownCapacity(7) == 8 && grownCapacity(8) == 8);
    static_assert(!shrinks(1, 3) && shrinks(1, 4) && !shrinks(3, 8) && shrinks(2, 7));
    // Into the block in place when it has room (the later siblings shift up
    // one word), else into a block of grownCapacity(n + 1) words.
    NodePool& below = pool(level - 1);
    const std::uint64_t r = pool(level)[parent];
    const unsigned mask = childMaskOf(r);
    const auto n = unsigned(pop8(mask));
    const auto rank = unsigned(pop8(mask & ((1u << child) - 1u)));
    const std::uint32_t oldFirst = firstChildOf(r);
    unsigned capacity = capacityOf(r);
    std::uint32_t first = oldFirst;
    std::uint64_t* w = below.data();
    if (n + 1 <= capacity) {
        for (unsigned i = n; i > rank; --i)
            w[first + i] = w[first + i - 1];
        noteMoved(level, mask & ~((1u << child) - 1u)); // the later siblings
    } else {
        capacity = grownCapacity(n + 1);
        first = below.allocate(capacity);
        w = below.data();
        for (unsigned i = 0; i < rank; ++i)
            w[first + i] = w[oldFirst + i];
        for (unsigned i = rank; i < n; ++i)
            w[first + i + 1] = w[oldFirst + i];
        if (n > 0)
            below.release(oldFirst, capacityOf(r));
        noteMoved(level, mask);
    }
    w[first + rank] = word;
    ++mStoredWords;
    const std::uint64_t updated = makeRecord(mask | (1u << child), fullMaskOf(r) & ~(1u << child), first, capacity);
    pool(level)[parent] = updated;
    const bool fresh = tableFresh();
    bumpGeneration();
    if (fresh) {
        if (level == mTableLevel + 1)
            updateTable(c, updated, 8);
        mTableGeneration = mGeneration;
    }
    return first + rank;
}

void Octree::removeFromBlock(NodePool& p, std::uint32_t& first, unsigned& capacity, unsigned n, unsigned rank)
{
    const std::uint32_t oldFirst = first;
    if (n == 1) {
        p.release(oldFirst, capacity);
        first = 0;
        capacity = 0;
    } else if (shrinks(n - 1, capacity)) {
        const unsigned oldCapacity = capacity;
        capacity = grownCapacity(n - 1);
        first = p.allocate(capacity); // a new block: the old one is still held
        std::uint64_t* w = p.data();
        for (unsigned i = 0, j = 0; i < n; ++i)
            if (i != rank)
                w[first + j++] = w[oldFirst + i];
        p.release(oldFirst, oldCapacity);
    } else {
        std::uint64_t* w = p.data() + first;
        for (unsigned i = rank; i + 1 < n; ++i)
            w[i] = w[i + 1];
    }
}

void Octree::removeChild(const Cursor& c, int level, std::uint32_t parent, unsigned child, bool becomesFull)
{
    // In place (the later siblings shift down one word) unless the block
    // empties or shrinks (see grownCapacity, shrinks).
    NodePool& below = pool(level - 1);
    const std::uint64_t r = pool(level)[parent];
    const unsigned mask = childMaskOf(r);
    VOXTREE_ASSERT((mask >> child) & 1u);
    const auto n = unsigned(pop8(mask));
    const auto rank = unsigned(pop8(mask & ((1u << child) - 1u)));
    const std::uint32_t oldFirst = firstChildOf(r);
    std::uint32_t first = oldFirst;
    unsigned capacity = capacityOf(r);
    removeFromBlock(below, first, capacity, n, rank);
    --mStoredWords;
    // The removed child, and the siblings after it (in place) or all (moved).
    noteMoved(level, n == 1 || first == oldFirst ? mask & ~((1u << child) - 1u) : mask);
    const unsigned full = becomesFull ? fullMaskOf(r) | (1u << child) : fullMaskOf(r);
    const std::uint64_t updated = makeRecord(mask & ~(1u << child), full, first, capacity);
    pool(level)[parent] = updated;
    const bool fresh = tableFresh();
    bumpGeneration();
    if (fresh) {
        if (level == mTableLevel + 1)
            updateTable(c, updated, child);
        mTableGeneration = mGeneration;
    }
}

std::uint32_t Octree::createChain(Cursor& c, int level, std::uint32_t parent, unsigned child)
{
    // Bottom up: the brick, then one record per level with it as its only
    // child, each in a new block of one word; the node at level - 1 goes
    // into the parent's block (insertChild: the siblings that move, the
    // table if that is its level).
    std::uint64_t word = 0;
    for (int l = kBrickLevel; l < level - 1; ++l) {
        const std::uint32_t at = pool(l).allocate(1);
        pool(l)[at] = word;
        ++mStoredWords;
        c.mIdx[std::size_t(l)] = at;
        if (l == mTableLevel && tableFresh())
            mTable[tableIndex(c.mX, c.mY, c.mZ)] = at;
        word = makeRecord(1u << childIndex(c.mX, c.mY, c.mZ, l), 0, at, 1);
    }
    c.mIdx[std::size_t(level - 1)] = insertChild(c, level, parent, child, word);
    return c.mIdx[std::size_t(kBrickLevel)];
}

void Octree::updateTable(const Cursor& c, std::uint64_t parentRecord, unsigned removedChild)
{
    // The children block of the table-level node's parent around the cursor
    // was reallocated: re-point every stored child, clear a removed one.
    const int t = mTableLevel;
    const std::uint32_t bx = (c.mX >> (t + 1)) << (t + 1), by = (c.mY >> (t + 1)) << (t + 1),
                        bz = (c.mZ >> (t + 1)) << (t + 1);
    const auto at = [&](unsigned i) {
        return tableIndex(bx | ((i & 1u) << t), by | (((i >> 1) & 1u) << t), bz | (((i >> 2) & 1u) << t));
    };
    if (removedChild < 8)
        mTable[at(removedChild)] = NodePool::kNull;
    const unsigned cm = childMaskOf(parentRecord);
    std::uint32_t next = firstChildOf(parentRecord);
    for (unsigned i = 0; i < 8; ++i)
        if (cm & (1u << i))
            mTable[at(i)] = next++;
}

void Octree::tableRec(std::uint64_t r, int level, std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    const unsigned cm = childMaskOf(r);
    std::uint32_t next = firstChildOf(r);
    for (unsigned i = 0; i < 8; ++i) {
        if (!(cm & (1u << i)))
            continue;
        const int cl = level - 1;
        const std::uint32_t cx = x | ((i & 1u) << cl), cy = y | (((i >> 1) & 1u) << cl), cz = z | ((i >> 2) << cl);
        const std::uint32_t idx = next++;
        if (cl == mTableLevel)
            mTable[tableIndex(cx, cy, cz)] = idx;
        else
            tableRec(pool(cl)[idx], cl, cx, cy, cz);
    }
}

void Octree::refreshTable()
{
    // Builds the table once the pools are large enough for it to pay (and
    // the budget allows), rebuilds it when an edit left it stale.
    if (mTableLevel == 0 || tableFresh())
        return;
    const std::size_t entries = std::size_t{1} << (3 * (mTop - mTableLevel));
    if (mTable.empty()) {
        const std::size_t tableBytes = entries * sizeof(std::uint32_t);
        const std::size_t pools = reservedBytes();
        if (pools < kTableMinRatio * tableBytes || pools + tableBytes > mBudget)
            return;
        mTable.resize(entries);
    }
    std::fill(mTable.begin(), mTable.end(), NodePool::kNull);
    tableRec(pool(mTop)[0], mTop, 0, 0, 0);
    mTableGeneration = mGeneration;
}

void Octree::collapseOrPrune(Cursor& c, int level, bool full)
{
    // The node at `level` on the cursor's path became full (or empty): turn it
    // into a bit of its parent, and repeat while the parent follows suit.
    while (level < mTop) {
        if (level + 1 > c.mKnown)
            extendPath(c);
        const std::uint32_t parent = c.mIdx[std::size_t(level + 1)];
        removeChild(c, level + 1, parent, childIndex(c.mX, c.mY, c.mZ, level), full);
        c.mValid = ++level;
        const std::uint64_t r = pool(level)[parent];
        const bool goOn = childMaskOf(r) == 0 && fullMaskOf(r) == (full ? 0xFFu : 0u);
        if (!goOn)
            break;
    }
}

bool Octree::setSolidUnderRecord(Cursor& c, std::uint32_t record, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                                 bool solid)
{
    // What the general path does for these two cases, without its path
    // bookkeeping: no descent (the record is known), no collapse or prune,
    // and only level 2 changes, so no level-3 record moves (the record
    // cache and the node table, whose level is 3 or more, stay true).
    const std::uint64_t r = pool(kRecordLevel)[record];
    const unsigned child = childIndex(x, y, z, kBrickLevel);
    const unsigned bit = 1u << child;
    const std::uint64_t m = std::uint64_t{1} << brickBit(x, y, z);
    const std::uint64_t key = brickKey(x, y, z);
    const unsigned mask = childMaskOf(r);
    std::uint32_t idx;
    if (mask & bit) {
        idx = childSlot(r, child);
        std::uint64_t& w = pool(kBrickLevel)[idx];
        const std::uint64_t after = solid ? (w | m) : (w & ~m);
        if (after == 0 || after == kAllBits)
            return removeBrickUnderRecord(c, record, x, y, z, after != 0);
        if (after != w) {
            w = after;
            mSolid = solid ? mSolid + 1 : mSolid - 1;
        }
    } else {
        if (!solid || (fullMaskOf(r) & bit))
            return false;
        ensureHeadroom(c); // may throw Error(Budget): nothing has changed yet
        // A new brick of one voxel: into the block in place when it has
        // room (the later siblings shift up one word), else into a block of
        // grownCapacity(n + 1) words, as insertChild does.
        NodePool& bricks = pool(kBrickLevel);
        const auto n = unsigned(pop8(mask)), rank = unsigned(pop8(mask & (bit - 1u)));
        std::uint32_t first = firstChildOf(r);
        unsigned capacity = capacityOf(r), moved, movedRank;
        std::uint64_t* w;
        if (n < capacity) {
            w = bricks.data() + first;
            for (unsigned i = n; i > rank; --i)
                w[i] = w[i - 1];
            moved = mask & ~(bit - 1u); // the later siblings
            movedRank = rank;
        } else {
            capacity = grownCapacity(n + 1);
            const std::uint32_t oldFirst = first;
            first = bricks.allocate(capacity);
            w = bricks.data() + first;
            const std::uint64_t* old = bricks.data() + oldFirst;
            for (unsigned i = 0; i < rank; ++i)
                w[i] = old[i];
            for (unsigned i = rank; i < n; ++i)
                w[i + 1] = old[i];
            if (n > 0)
                bricks.release(oldFirst, capacityOf(r));
            moved = mask;
            movedRank = 0;
        }
        w[rank] = m;
        idx = first + rank;
        ++mStoredWords;
        ++mSolid;
        pool(kRecordLevel)[record] = makeRecord(mask | bit, fullMaskOf(r), first, capacity);
        const bool fresh = tableFresh();
        bumpGeneration();
        if (fresh)
            mTableGeneration = mGeneration;
        // Re-point the cursor's cache entries of the siblings that moved
        // (refreshBricksNear): the one of old rank k is now at first + k, or
        // first + k + 1 after the new brick. No uniform entry of another
        // brick changed; the one of the new brick's slot is overwritten below.
        const std::uint64_t key0 = key & ~kSiblingKeys[7]; // the key of child 0's brick
        for (std::uint32_t at = first + movedRank; moved != 0; moved &= moved - 1, ++at) {
            const auto i = unsigned(std::countr_zero(moved));
            const std::uint64_t k = key0 | kSiblingKeys[i];
            Cursor::CacheEntry& e = brickEntry(*c.mCache, k);
            if (e.key == k)
                e.value = brickValue(bricks.data() + at + unsigned(i > child));
        }
    }
    c.mX = x;
    c.mY = y;
    c.mZ = z;
    c.mIdx[std::size_t(kRecordLevel)] = record;
    c.mIdx[std::size_t(kBrickLevel)] = idx;
    c.mValid = kBrickLevel;
    c.mKnown = kRecordLevel;
    std::uint64_t* const w = standOnBrick(c, x, y, z, pool(kBrickLevel).data() + idx);
    Cursor::CacheEntry& e = brickEntry(*c.mCache, key);
    e.key = key;
    e.value = brickValue(w);
    c.mGeneration = mGeneration;
    return true;
}

bool Octree::removeBrickUnderRecord(Cursor& c, std::uint32_t record, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                                    bool fills)
{
    // The voxel's edit fills (or empties) its stored brick: the brick
    // becomes a full bit (or no bit) of its level-3 record, as
    // collapseOrPrune's first step (removeChild) does, unless that leaves
    // the record uniform (then the general path collapses or prunes
    // upward). Only level 2 moves, as in the lean creation.
    const std::uint64_t r = pool(kRecordLevel)[record];
    const unsigned child = childIndex(x, y, z, kBrickLevel);
    const unsigned bit = 1u << child;
    const unsigned mask = childMaskOf(r), left = mask & ~bit;
    const unsigned full = fills ? fullMaskOf(r) | bit : fullMaskOf(r);
    if (left == 0 && (full == 0 || full == 0xFFu))
        return false;
    ensureHeadroom(c); // may throw Error(Budget): nothing has changed yet
    NodePool& bricks = pool(kBrickLevel);
    const auto n = unsigned(pop8(mask)), rank = unsigned(pop8(mask & (bit - 1u)));
    const std::uint32_t oldFirst = firstChildOf(r);
    std::uint32_t first = oldFirst;
    unsigned capacity = capacityOf(r);
    removeFromBlock(bricks, first, capacity, n, rank);
    // The siblings that moved: all of them (none when the block emptied:
    // left is 0), or in place the later ones.
    unsigned moved = first == oldFirst ? left & ~(bit - 1u) : left;
    --mStoredWords;
    mSolid = fills ? mSolid + 1 : mSolid - 1;
    pool(kRecordLevel)[record] = makeRecord(left, full, first, capacity);
    const bool fresh = tableFresh();
    bumpGeneration();
    if (fresh)
        mTableGeneration = mGeneration; // the table names records of level 3 and up: none moved
    // Re-point the cursor's entries of the siblings that moved (their rank
    // among the stored children is their new place). No uniform node the
    // cursor cached changed: none held this brick, which was partial, and
    // the record stays partial; the brick's own entry becomes the uniform
    // node of level 2 below.
    const std::uint64_t key0 = brickKey(x, y, z) & ~kSiblingKeys[7];
    for (; moved != 0; moved &= moved - 1) {
        const auto i = unsigned(std::countr_zero(moved));
        const std::uint64_t k = key0 | kSiblingKeys[i];
        Cursor::CacheEntry& e = brickEntry(*c.mCache, k);
        if (e.key == k)
            e.value = brickValue(bricks.data() + first + pop8(left & ((1u << i) - 1u)));
    }
    c.mX = x;
    c.mY = y;
    c.mZ = z;
    c.mIdx[std::size_t(kRecordLevel)] = record;
    c.mValid = c.mKnown = kRecordLevel;
    standOnUniform(c, x, y, z, kBrickLevel, fills, true);
    c.mGeneration = mGeneration;
    return true;
}

bool Octree::setSolidUnderNode4(Cursor& c, std::uint32_t node4, std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    // What the general path does when its descent from the level-4 node
    // finds the level-3 child absent (createChain from level 4), or stored
    // (setSolidUnderRecord on it), without the descent and its path
    // bookkeeping. A new level-3 node: a one-word brick holding the
    // voxel, a level-3 record with that brick as its only child, inserted
    // into the level-4 node's block (insertChild: the siblings that move,
    // the node table when its level is 3). Only level-3 records move (the
    // level-4 node keeps its place), so only the record cache needs
    // re-pointing; bricks move nowhere.
    const std::uint64_t r = pool(kNode4Level)[node4];
    const unsigned child = childIndex(x, y, z, kRecordLevel);
    if ((childMaskOf(r) >> child) & 1u) {
        // Stored, and the record cache missed it: the lean path one level down.
        if (!setSolidUnderRecord(c, childSlot(r, child), x, y, z, true))
            return false;
        c.mIdx[std::size_t(kNode4Level)] = node4;
        c.mKnown = kNode4Level;
        rememberRecord(c);
        return true;
    }
    if ((fullMaskOf(r) >> child) & 1u)
        return false;  // nothing to do: the general path stands on the full node
    ensureHeadroom(c); // may throw Error(Budget): nothing has changed yet
    // (insertChild's table update reads the cursor's voxel.)
    c.mX = x;
    c.mY = y;
    c.mZ = z;
    NodePool& bricks = pool(kBrickLevel);
    const std::uint32_t brick = bricks.allocate(1);
    bricks[brick] = std::uint64_t{1} << brickBit(x, y, z);
    ++mStoredWords;
    ++mSolid;
    mMovedRecords = 0;
    const std::uint64_t record = makeRecord(1u << childIndex(x, y, z, kBrickLevel), 0, brick, 1);
    c.mIdx[std::size_t(kNode4Level)] = node4;
    c.mIdx[std::size_t(kRecordLevel)] = insertChild(c, kNode4Level, node4, child, record);
    c.mIdx[std::size_t(kBrickLevel)] = brick;
    c.mValid = kBrickLevel;
    c.mKnown = kNode4Level;
    if (mMovedRecords)
        refreshNodesNear<kRecordLevel>(c, x, y, z, mMovedRecords);
    forgetUniforms(c); // uniform entries of the new node's empty bricks named larger nodes
    rememberRecord(c);
    standOnSlowBrick(c, x, y, z, brick);
    c.mGeneration = mGeneration;
    return true;
}

void Octree::setSolidSlow(Cursor& c, std::int64_t x, std::int64_t y, std::int64_t z, bool solid)
{
    if (!inBounds(x, y, z))
        throwOutOfRange(x, y, z, size());
    const auto ux = std::uint32_t(x), uy = std::uint32_t(y), uz = std::uint32_t(z);
    unsigned ask = kAskRecord | kAskNode4; // the caches the descent asks: those not asked here
    if (c.mGeneration == mGeneration && c.mCache) {
        // The common case, a brick to create or one the brick cache missed
        // under a level-3 node the cursor knows: the lean path.
        const Cursor::NodeEntry& e = c.mCache->record[recordSlot(ux, uy, uz)];
        if (e.key == recordKey(ux, uy, uz)) {
            if (setSolidUnderRecord(c, e.idx, ux, uy, uz, solid))
                return;
        } else {
            ask = kAskNode4; // the record cache missed: not asked again
            if (solid && mTop > kNode4Level) {
                // A level-3 node to create under a level-4 node the cursor's
                // edits passed: the lean chain.
                const Cursor::NodeEntry& e4 = c.mCache->node4[node4Slot(ux, uy, uz)];
                if (e4.key == node4Key(ux, uy, uz) && setSolidUnderNode4(c, e4.idx, ux, uy, uz))
                    return;
                ask = 0; // (a hit declined only for a full level-3 node: the descent finds it)
            }
        }
    }
    if (!mTable.empty() && !tableFresh())
        refreshTable(); // a whole-tree edit or a copy left it stale
    int level = startDescent(c, ux, uy, uz, ask);
    std::uint32_t idx = c.mIdx[std::size_t(level)];
    const std::uint64_t generationBefore = mGeneration;
    mMovedBricks = 0;
    mMovedRecords = 0;
    mMovedNodes4 = 0;
    bool headroom = false;
    const auto ensureHeadroomOnce = [this, &c](bool& done) {
        if (!done) {
            c.mGeneration = ~mGeneration; // the cursor's path is only trusted again once we finish
            ensureHeadroom(c);
            done = true;
        }
    };
    while (level > kBrickLevel) {
        const std::uint64_t r = pool(level)[idx];
        const unsigned child = childIndex(ux, uy, uz, level - 1);
        const unsigned bit = 1u << child;
        if (fullMaskOf(r) & bit) {
            if (solid) {
                c.mValid = level;
                c.mGeneration = mGeneration;
                standOnUniform(c, ux, uy, uz, level - 1, true, false);
                return;
            }
            // Expand the full child: 7 full grandchildren and the one we descend into.
            ensureHeadroomOnce(headroom);
            idx = insertChild(c, level, idx, child, level - 1 == kBrickLevel ? kAllBits : makeRecord(0, 0xFFu, 0, 0));
        } else if (!(childMaskOf(r) & bit)) {
            if (!solid) {
                c.mValid = level;
                c.mGeneration = mGeneration;
                return;
            }
            ensureHeadroomOnce(headroom);
            idx = createChain(c, level, idx, child); // an empty brick, filled below
            level = kBrickLevel;
            break;
        } else {
            idx = childSlot(r, child);
        }
        c.mIdx[std::size_t(--level)] = idx;
    }
    c.mValid = kBrickLevel;
    const std::uint64_t m = std::uint64_t{1} << brickBit(ux, uy, uz);
    const std::uint64_t before = pool(kBrickLevel)[idx];
    const std::uint64_t after = solid ? (before | m) : (before & ~m);
    if (after != before) {
        const bool restructure = after == kAllBits || after == 0;
        if (restructure)
            ensureHeadroomOnce(headroom); // removal copies the siblings into a smaller block
        pool(kBrickLevel)[idx] = after;
        mSolid = solid ? mSolid + 1 : mSolid - 1;
        if (restructure)
            collapseOrPrune(c, kBrickLevel, after == kAllBits);
    }
    if (mGeneration != generationBefore) {
        if (mMovedBricks)
            refreshBricksNear(c, ux, uy, uz);
        if (mMovedRecords)
            refreshNodesNear<kRecordLevel>(c, ux, uy, uz, mMovedRecords);
        if (mMovedNodes4)
            refreshNodesNear<kNode4Level>(c, ux, uy, uz, mMovedNodes4);
        forgetUniforms(c);
    }
    rememberRecord(c);
    rememberNode4(c);
    if (c.mValid == kBrickLevel)
        standOnSlowBrick(c, ux, uy, uz, c.mIdx[std::size_t(kBrickLevel)]);
    c.mGeneration = mGeneration;
}

void Octree::clear()
{
    for (NodePool& p : mPools)
        p.reset();
    pool(mTop).allocate(1);
    pool(mTop)[0] = 0;
    mSolid = 0;
    mStoredWords = 1;
    mEditsBeforeHeadroomCheck = 0;
    std::vector<std::uint32_t>().swap(mTable);
    bumpGeneration();
}

// ------------------------------------------------------ whole-subtree helpers

Octree::Slot Octree::rootSlot() const
{
    const std::uint64_t r = pool(mTop)[0];
    if (childMaskOf(r) == 0 && fullMaskOf(r) == 0)
        return {State::Empty, 0};
    if (childMaskOf(r) == 0 && fullMaskOf(r) == 0xFFu)
        return {State::Full, 0};
    return {State::Partial, r};
}

void Octree::setRoot(Slot s)
{
    mEditsBeforeHeadroomCheck = 0;
    pool(mTop)[0] = s.state == State::Partial ? s.word : s.state == State::Full ? makeRecord(0, 0xFFu, 0, 0) : 0;
    bumpGeneration();
    refreshTable();
}

void Octree::unpackFrom(const Octree& tree, Slot s, int level, std::array<Slot, 8>& kids)
{
    VOXTREE_ASSERT(level > kBrickLevel);
    if (s.state != State::Partial) {
        kids.fill({s.state, 0});
        return;
    }
    const unsigned cm = childMaskOf(s.word), fm = fullMaskOf(s.word);
    std::uint32_t next = firstChildOf(s.word);
    for (unsigned i = 0; i < 8; ++i) {
        if (cm & (1u << i))
            kids[i] = {State::Partial, tree.pool(level - 1)[next++]};
        else
            kids[i] = {(fm & (1u << i)) ? State::Full : State::Empty, 0};
    }
}

void Octree::unpack(Slot s, int level, std::array<Slot, 8>& kids) const
{
    unpackFrom(*this, s, level, kids);
}

Octree::Slot Octree::pack(int level, const std::array<Slot, 8>& kids)
{
    unsigned cm = 0, fm = 0;
    for (unsigned i = 0; i < 8; ++i) {
        if (kids[i].state == State::Partial)
            cm |= 1u << i;
        else if (kids[i].state == State::Full)
            fm |= 1u << i;
    }
    if (cm == 0 && fm == 0)
        return {State::Empty, 0};
    if (cm == 0 && fm == 0xFFu)
        return {State::Full, 0};
    std::uint32_t first = 0;
    if (cm != 0) {
        NodePool& below = pool(level - 1);
        first = below.allocate(pop8(cm));
        mStoredWords += pop8(cm);
        std::uint32_t next = first;
        for (unsigned i = 0; i < 8; ++i)
            if (cm & (1u << i))
                below[next++] = kids[i].word;
    }
    bumpGeneration();
    return {State::Partial, makeRecord(cm, fm, first, pop8(cm))};
}

void Octree::releaseBlock(std::uint64_t record, int level)
{
    if (childMaskOf(record) == 0)
        return;
    pool(level - 1).release(firstChildOf(record), capacityOf(record));
    mStoredWords -= pop8(childMaskOf(record));
}

void Octree::releaseSlot(Slot s, int level)
{
    if (s.state != State::Partial || level == kBrickLevel)
        return;
    const unsigned cm = childMaskOf(s.word);
    if (cm == 0)
        return;
    const std::uint32_t first = firstChildOf(s.word);
    const auto n = pop8(cm);
    if (level - 1 > kBrickLevel)
        for (unsigned i = 0; i < n; ++i)
            releaseSlot({State::Partial, pool(level - 1)[first + i]}, level - 1);
    releaseBlock(s.word, level);
    bumpGeneration();
}

Octree::Slot Octree::copySubtree(const Octree& from, Slot s, int level)
{
    if (s.state != State::Partial || level == kBrickLevel)
        return s;
    std::array<Slot, 8> kids;
    unpackFrom(from, s, level, kids);
    for (Slot& k : kids)
        k = copySubtree(from, k, level - 1);
    return pack(level, kids);
}

// -------------------------------------------------------------- bulk edits

Octree::Slot Octree::fillRec(Slot node, int level, Index3 origin, const Box& box, bool solid)
{
    const std::int64_t s = nodeSize(level) - 1;
    const Box region{origin, {origin.x + s, origin.y + s, origin.z + s}};
    const Box inside = intersect(region, box);
    if (inside.empty())
        return node;
    if (node.state == (solid ? State::Full : State::Empty))
        return node;
    if (inside == region) {
        releaseSlot(node, level);
        return {solid ? State::Full : State::Empty, 0};
    }
    if (level == kBrickLevel) {
        std::uint64_t w = node.state == State::Full ? kAllBits : node.state == State::Empty ? 0 : node.word;
        const std::uint64_t m = boxMaskInBrick(inside, origin);
        w = solid ? (w | m) : (w & ~m);
        if (w == 0)
            return {State::Empty, 0};
        if (w == kAllBits)
            return {State::Full, 0};
        return {State::Partial, w};
    }
    std::array<Slot, 8> kids;
    unpack(node, level, kids);
    for (unsigned i = 0; i < 8; ++i)
        kids[i] = fillRec(kids[i], level - 1, origin + childOffset(i, level - 1), inside, solid);
    if (node.state == State::Partial)
        releaseBlock(node.word, level);
    return pack(level, kids);
}

void Octree::fillBox(const Box& box, bool solid)
{
    if (box.empty())
        return;
    if (!bounds().contains(box))
        throw Error(Error::Kind::OutOfRange, "box (" + std::to_string(box.min.x) + ", " + std::to_string(box.min.y) +
                                                 ", " + std::to_string(box.min.z) + ")-(" + std::to_string(box.max.x) +
                                                 ", " + std::to_string(box.max.y) + ", " + std::to_string(box.max.z) +
                                                 ") is not inside the grid [0, " + std::to_string(size()) +
                                                 ") on each axis");
    // The rebuild holds old and new blocks of a node at once: allow twice the estimate.
    if (const double need = 2 * estimateFillBytes(box); double(reservedBytes()) + need > double(mBudget))
        overBudget(need, solid ? "filling this box" : "clearing this box");
    const Slot root = rootSlot();
    Slot result = fillRec(root, mTop, {0, 0, 0}, box, solid);
    setRoot(result);
    recount();
}

Octree::Slot Octree::mergeRec(Slot a, const Octree& other, Slot b, int level)
{
    if (b.state == State::Empty || a.state == State::Full)
        return a;
    if (b.state == State::Full) {
        releaseSlot(a, level);
        return {State::Full, 0};
    }
    if (a.state == State::Empty)
        return copySubtree(other, b, level);
    if (level == kBrickLevel) {
        const std::uint64_t w = a.word | b.word;
        return w == kAllBits ? Slot{State::Full, 0} : Slot{State::Partial, w};
    }
    std::array<Slot, 8> ka, kb;
    unpack(a, level, ka);
    unpackFrom(other, b, level, kb);
    for (unsigned i = 0; i < 8; ++i)
        ka[i] = mergeRec(ka[i], other, kb[i], level - 1);
    releaseBlock(a.word, level);
    return pack(level, ka);
}

void Octree::merge(const Octree& other)
{
    if (other.mLevels != mLevels)
        throw Error(Error::Kind::InvalidArgument, "cannot merge an octree of " + std::to_string(other.mLevels) +
                                                      " levels into one of " + std::to_string(mLevels));
    if (&other == this)
        return;
    if (const double need = 2 * double(other.bytes()); double(reservedBytes()) + need > double(mBudget))
        overBudget(need, "merging these octrees");
    setRoot(mergeRec(rootSlot(), other, other.rootSlot(), mTop));
    recount();
}

void Octree::compact()
{
    Octree fresh(mLevels);
    fresh.setRoot(fresh.copySubtree(*this, rootSlot(), mTop));
    fresh.mSolid = mSolid;
    *this = std::move(fresh);
}

// --------------------------------------------------------------- inspection

std::uint64_t Octree::countSolid(Slot s, int level) const
{
    if (s.state == State::Empty)
        return 0;
    if (s.state == State::Full)
        return std::uint64_t{1} << (3 * level);
    if (level == kBrickLevel)
        return std::uint64_t(std::popcount(s.word));
    std::array<Slot, 8> kids;
    unpack(s, level, kids);
    std::uint64_t n = 0;
    for (const Slot& k : kids)
        n += countSolid(k, level - 1);
    return n;
}

void Octree::recount()
{
    mSolid = countSolid(rootSlot(), mTop);
}

void Octree::visit(Slot s, int level, Index3 origin, int minLevel, const std::function<void(const Node&)>& fn,
                   bool leavesOnly) const
{
    // Calls fn for the logical nodes at levels >= minLevel in this subtree
    // (only full ones when leavesOnly); levels above mLevels are storage
    // padding of small trees and are never reported.
    if (s.state == State::Empty)
        return;
    const std::int64_t sz = nodeSize(level) - 1;
    const Node self{level, {origin, {origin.x + sz, origin.y + sz, origin.z + sz}}, s.state == State::Full};
    if (level <= mLevels && level >= minLevel && (!leavesOnly || self.full))
        fn(self);
    if (s.state == State::Full || level <= minLevel)
        return;
    if (level == kBrickLevel) {
        for (unsigned sub = 0; sub < 8; ++sub) {
            const std::uint64_t bits = s.word & kSubBlock[sub];
            if (bits == 0)
                continue;
            const Index3 so = origin + childOffset(sub, 1);
            const bool subFull = bits == kSubBlock[sub];
            if (1 <= mLevels && (!leavesOnly || subFull))
                fn(Node{1, {so, {so.x + 1, so.y + 1, so.z + 1}}, subFull});
            if (subFull || minLevel > 0)
                continue;
            for (unsigned v = 0; v < 8; ++v) {
                const Index3 p = so + childOffset(v, 0);
                if ((s.word >> brickBit(std::uint32_t(p.x), std::uint32_t(p.y), std::uint32_t(p.z))) & 1u)
                    fn(Node{0, {p, p}, true});
            }
        }
        return;
    }
    std::array<Slot, 8> kids;
    unpack(s, level, kids);
    for (unsigned i = 0; i < 8; ++i)
        visit(kids[i], level - 1, origin + childOffset(i, level - 1), minLevel, fn, leavesOnly);
}

std::vector<std::uint64_t> Octree::nodesPerLevel() const
{
    std::vector<std::uint64_t> counts(std::size_t(mLevels) + 1, 0);
    visit(
        rootSlot(), mTop, {0, 0, 0}, 0, [&](const Node& n) { ++counts[std::size_t(n.level)]; }, false);
    return counts;
}

void Octree::forEachNode(int level, const std::function<void(const Node&)>& fn) const
{
    if (level < 0 || level > mLevels)
        throw Error(Error::Kind::OutOfRange,
                    "level " + std::to_string(level) + " is outside 0.." + std::to_string(mLevels));
    visit(
        rootSlot(), mTop, {0, 0, 0}, level,
        [&](const Node& n) {
            if (n.level == level)
                fn(n);
        },
        false);
}

void Octree::forEachLeaf(const std::function<void(const Node&)>& fn) const
{
    visit(rootSlot(), mTop, {0, 0, 0}, 0, fn, true);
}

std::size_t Octree::capacityBytes() const
{
    std::size_t words = 0;
    for (const NodePool& p : mPools)
        words += p.liveWords();
    return words * sizeof(std::uint64_t);
}

std::size_t Octree::reservedBytes() const
{
    std::size_t words = 0;
    for (const NodePool& p : mPools)
        words += p.capacityWords();
    return words * sizeof(std::uint64_t) + mTable.capacity() * sizeof(std::uint32_t);
}

bool Octree::operator==(const Octree& other) const
{
    if (mLevels != other.mLevels || mSolid != other.mSolid)
        return false;
    // Storage is canonical, so equal voxel sets have equal structure.
    const std::function<bool(Slot, Slot, int)> same = [&](Slot a, Slot b, int level) {
        if (a.state != b.state)
            return false;
        if (a.state != State::Partial)
            return true;
        if (level == kBrickLevel)
            return a.word == b.word;
        if ((a.word & 0xFFFFu) != (b.word & 0xFFFFu))
            return false;
        std::array<Slot, 8> ka, kb;
        unpack(a, level, ka);
        unpackFrom(other, b, level, kb);
        for (unsigned i = 0; i < 8; ++i)
            if (!same(ka[i], kb[i], level - 1))
                return false;
        return true;
    };
    return same(rootSlot(), other.rootSlot(), mTop);
}

bool Octree::validate() const
{
    std::uint64_t words = 1, capacityWords = 1; // the root
    const auto blockOk = [](std::uint64_t r) {
        const unsigned n = pop8(childMaskOf(r)), capacity = capacityOf(r);
        return capacity >= n && capacity <= NodePool::kMaxBlock && (n == 0) == (capacity == 0) && capacity <= 3 * n;
    };
    const std::function<bool(Slot, int, Index3)> ok = [&](Slot s, int level, Index3 origin) {
        if (s.state != State::Partial)
            return true;
        const std::int64_t sz = nodeSize(level) - 1;
        if (!overlaps(bounds(), {origin, {origin.x + sz, origin.y + sz, origin.z + sz}}))
            return false; // stored outside the grid
        if (level == kBrickLevel) {
            if (s.word == 0 || s.word == kAllBits)
                return false;
            for (unsigned bit = 0; bit < 64; ++bit)
                if (((s.word >> bit) & 1u) && !bounds().contains(origin + brickBitOffset(bit)))
                    return false;
            return true;
        }
        const unsigned cm = childMaskOf(s.word), fm = fullMaskOf(s.word);
        if ((cm & fm) != 0 || (cm == 0 && (fm == 0 || fm == 0xFFu)))
            return false;
        if (!blockOk(s.word))
            return false;
        words += pop8(cm);
        capacityWords += capacityOf(s.word);
        std::array<Slot, 8> kids;
        unpack(s, level, kids);
        for (unsigned i = 0; i < 8; ++i) {
            const Index3 o = origin + childOffset(i, level - 1);
            if (kids[i].state == State::Full &&
                !bounds().contains(Box{
                    o, {o.x + nodeSize(level - 1) - 1, o.y + nodeSize(level - 1) - 1, o.z + nodeSize(level - 1) - 1}}))
                return false;
            if (!ok(kids[i], level - 1, o))
                return false;
        }
        return true;
    };
    const Slot root = rootSlot();
    if (root.state == State::Partial && (childMaskOf(root.word) & fullMaskOf(root.word)) != 0)
        return false;
    if (!blockOk(pool(mTop)[0]) || !ok(root, mTop, {0, 0, 0}))
        return false;
    // The node table, while trusted, names every stored record of its
    // level by its pool index, and nothing else.
    if (tableFresh()) {
        std::size_t named = 0;
        const std::function<bool(std::uint64_t, int, std::uint32_t, std::uint32_t, std::uint32_t)> table =
            [&](std::uint64_t r, int level, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
                const unsigned cm = childMaskOf(r);
                std::uint32_t next = firstChildOf(r);
                const int cl = level - 1;
                for (unsigned i = 0; i < 8; ++i) {
                    if (!(cm & (1u << i)))
                        continue;
                    const std::uint32_t cx = x | ((i & 1u) << cl), cy = y | (((i >> 1) & 1u) << cl),
                                        cz = z | ((i >> 2) << cl);
                    const std::uint32_t idx = next++;
                    if (cl == mTableLevel) {
                        if (mTable[tableIndex(cx, cy, cz)] != idx)
                            return false;
                        ++named;
                    } else if (!table(pool(cl)[idx], cl, cx, cy, cz)) {
                        return false;
                    }
                }
                return true;
            };
        if (!table(pool(mTop)[0], mTop, 0, 0, 0) ||
            std::size_t(std::count_if(mTable.begin(), mTable.end(),
                                      [](std::uint32_t e) { return e != NodePool::kNull; })) != named)
            return false;
    }
    return words * sizeof(std::uint64_t) == bytes() && capacityWords * sizeof(std::uint64_t) == capacityBytes() &&
           countSolid(root, mTop) == mSolid;
}

} // namespace voxtree
