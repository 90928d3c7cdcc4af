#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>

namespace voxtree {

namespace {

/// Bits set in a 64-bit word without the popcnt instruction (baseline x86-64).
constexpr unsigned popcount64(std::uint64_t v)
{
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return unsigned((v * 0x0101010101010101ull) >> 56);
}
static_assert(popcount64(~std::uint64_t{0}) == 64 && popcount64(0x8000000000000001ull) == 2);

/// A logical node as listed by Octree::forEachNode: its min corner packed
/// as a Morton key (63 bits at most) and whether it is full (top bit).
constexpr std::uint64_t kFullBit = std::uint64_t{1} << 63;

std::uint64_t packNode(const Octree::Node& n)
{
    const Index3 p = n.bounds.min;
    return mortonKey(std::uint32_t(p.x), std::uint32_t(p.y), std::uint32_t(p.z)) | (n.full ? kFullBit : 0);
}

/// Morton key of the parent (at level + 1) of a node at `level`, as a key
/// of its min corner.
constexpr std::uint64_t parentKey(std::uint64_t key, int level)
{
    return (key & ~kFullBit) & ~((std::uint64_t{1} << (3 * (level + 1))) - 1);
}

} // namespace

OctreeSnapshot::OctreeSnapshot(const Octree& tree)
    : mLevels(tree.levels()), mTop(std::max(tree.levels(), 3)), mSolid(tree.solidVoxelCount())
{
    // Logical nodes of levels >= 2, by level, in Morton order, from one walk
    // of the leaves (which come in Morton order): a leaf is listed at its
    // level (full) and each of its ancestors once (partial), the first time
    // one of their leaves comes by. The children of the partial nodes of
    // level L are then exactly the nodes listed at L - 1, contiguous and in
    // child order. Leaves below level 2 go into the brick of their level-2
    // ancestor, the last one listed. Above a small tree's root the storage
    // padding comes out as one partial node at 0 per level.
    std::vector<std::vector<std::uint64_t>> lists(std::size_t(mTop) + 1);
    std::vector<std::uint64_t>& bricks = mWords[kBrickLevel];
    tree.forEachLeaf([&](const Octree::Node& n) {
        const std::uint64_t key = packNode(n) & ~kFullBit;
        for (int level = std::max(n.level + 1, kBrickLevel); level <= mTop; ++level) {
            const std::uint64_t ancestor = key & ~((std::uint64_t{1} << (3 * level)) - 1);
            std::vector<std::uint64_t>& list = lists[std::size_t(level)];
            if (!list.empty() && list.back() == ancestor)
                break; // and so are all its ancestors
            list.push_back(ancestor);
            if (level == kBrickLevel)
                bricks.push_back(0);
        }
        const Index3 p = n.bounds.min;
        const auto x = std::uint32_t(p.x), y = std::uint32_t(p.y), z = std::uint32_t(p.z);
        if (n.level >= kBrickLevel)
            lists[std::size_t(n.level)].push_back(key | kFullBit);
        else if (n.level == 1)
            bricks.back() |= kSubBlock[childIndex(x, y, z, 1)];
        else
            bricks.back() |= std::uint64_t{1} << brickBit(x, y, z);
    });

    // Records, bottom up, with their solid counts.
    std::vector<std::uint64_t> belowCounts(bricks.size());
    for (std::size_t i = 0; i < bricks.size(); ++i)
        belowCounts[i] = popcount64(bricks[i]);
    for (int level = 3; level <= mTop; ++level) {
        const std::vector<std::uint64_t>& nodes = lists[std::size_t(level)];
        const std::vector<std::uint64_t>& children = lists[std::size_t(level - 1)];
        std::vector<std::uint64_t>& records = mWords[std::size_t(level)];
        std::vector<float>& density = mDensity[std::size_t(level)];
        std::vector<std::uint64_t> counts;
        const std::uint64_t childVoxels = std::uint64_t{1} << (3 * (level - 1));
        std::size_t c = 0;        // next entry of `children`
        std::uint32_t stored = 0; // partial children consumed so far
        for (std::uint64_t key : nodes) {
            if (key & kFullBit)
                continue;
            unsigned childMask = 0, fullMask = 0;
            const std::uint32_t first = stored;
            std::uint64_t count = 0;
            while (c < children.size() && parentKey(children[c], level - 1) == key) {
                const unsigned child = unsigned(((children[c] & ~kFullBit) >> (3 * (level - 1))) & 7u);
                if (children[c] & kFullBit) {
                    fullMask |= 1u << child;
                    count += childVoxels;
                } else {
                    childMask |= 1u << child;
                    count += belowCounts[stored++];
                }
                ++c;
            }
            records.push_back(std::uint64_t(childMask) | (std::uint64_t(fullMask) << 8) |
                              (std::uint64_t(childMask ? first : 0) << 32));
            counts.push_back(count);
            density.push_back(float(double(count) / double(childVoxels * 8)));
        }
        VOXTREE_ASSERT(c == children.size());
        belowCounts = std::move(counts);
    }
    // The root: always one record at the top, possibly empty or full.
    std::vector<std::uint64_t>& root = mWords[std::size_t(mTop)];
    if (root.empty()) {
        const bool full = !lists[std::size_t(mTop)].empty(); // listed but not partial: the full root
        root.push_back(full ? std::uint64_t{0xFF} << 8 : 0);
        mDensity[std::size_t(mTop)].push_back(full ? 1.0f : 0.0f);
    }
    VOXTREE_ASSERT(root.size() == 1);
    buildWide(lists);

    // The dense table below the top: only worth it for deep trees.
    mTableLevel = mTop;
    if (mTop - kTableBits >= 3 && mLevels == mTop) {
        mTableLevel = mTop - kTableBits;
        mTable.assign(std::size_t{1} << (3 * kTableBits), 0);
        const std::uint64_t r = root[0];
        if (childMaskOf(r) == 0 && (fullMaskOf(r) == 0 || fullMaskOf(r) == 0xFFu))
            std::fill(mTable.begin(), mTable.end(), (fullMaskOf(r) ? kTableSolid : 0u) | std::uint32_t(mTop));
        else
            fillTable(mTop, 0, {0, 0, 0});
    }
    buildCoarse(lists);
}

namespace {

/// The min corner of a node from its Morton key (inverse of mortonKey).
Index3 keyCorner(std::uint64_t key)
{
    std::int64_t c[3] = {0, 0, 0};
    for (int bit = 0; bit < 63; ++bit)
        c[bit % 3] |= std::int64_t((key >> bit) & 1u) << (bit / 3);
    return {c[0], c[1], c[2]};
}

} // namespace

std::uint64_t OctreeSnapshot::buildMap(const std::vector<std::vector<std::uint64_t>>& lists, int sideBits,
                                       std::vector<std::uint64_t>& rows) const
{
    const int cube = mLevels - sideBits;
    rows.assign(std::size_t{1} << (2 * sideBits), 0);
    const std::int64_t grid = size();
    // Marks the cubes the node [min, min + 2^level) overlaps in the grid.
    const auto mark = [&](Index3 min, int level) {
        const std::int64_t s = nodeSize(level);
        if (min.x >= grid || min.y >= grid || min.z >= grid)
            return; // storage padding of a small tree
        const std::int64_t x0 = min.x >> cube, x1 = (std::min(min.x + s, grid) - 1) >> cube;
        const std::uint64_t row = (~std::uint64_t{0} << x0) & (~std::uint64_t{0} >> (63 - x1));
        for (std::int64_t z = min.z >> cube; z <= (std::min(min.z + s, grid) - 1) >> cube; ++z)
            for (std::int64_t y = min.y >> cube; y <= (std::min(min.y + s, grid) - 1) >> cube; ++y)
                rows[std::size_t((z << sideBits) | y)] |= row;
    };
    // Every solid voxel lies in a full node of level >= 2 (listed full at
    // its level), or in a brick; and each partial node of the cubes' level
    // (>= 2) is listed there.
    for (int level = std::max(cube, kBrickLevel); level <= mTop; ++level)
        for (std::uint64_t e : lists[std::size_t(level)])
            if ((e & kFullBit) || level == cube)
                mark(keyCorner(e & ~kFullBit), level);
    if (cube < kBrickLevel) {
        std::size_t b = 0;
        for (std::uint64_t e : lists[kBrickLevel]) {
            if (e & kFullBit)
                continue;
            const Index3 o = keyCorner(e);
            const std::uint64_t brick = mWords[kBrickLevel][b++];
            for (unsigned bit = 0; bit < 64; ++bit)
                if ((brick >> bit) & 1u)
                    mark(o + brickBitOffset(bit), 0);
        }
    }
    std::uint64_t solid = 0;
    for (std::uint64_t row : rows)
        solid += popcount64(row);
    return solid;
}

void OctreeSnapshot::buildCoarse(const std::vector<std::vector<std::uint64_t>>& lists)
{
    // Sized by the rest: 32 cubes per axis (8 KiB) from 128 KiB on,
    // otherwise 16 (2 KiB); never more than the grid's side, so small grids
    // get cubes of single voxels. (64 per axis, cubes of 16 voxels in a
    // 1024^3 grid, measured more row reads than it saved on 32-voxel rays
    // as the only map; as a second one behind it, see fineRows(), it
    // decides a third of the segments the first cannot.)
    const std::size_t rest = bytes();
    int sideBits = rest >= (std::size_t{128} << 10) ? 5 : 4;
    sideBits = std::min(sideBits, mLevels);
    mCoarseSideBits = sideBits;
    mCoarseLevel = mLevels - sideBits;
    mCoarseSolid = buildMap(lists, sideBits, mCoarse);
    // The fine map: 64 cubes per axis (32 KiB) from 512 KiB on, where the
    // coarse map is of use (fewer than 3/4 of its cubes solid), and kept
    // only when it is sparse the same way.
    const std::uint64_t coarseCubes = std::uint64_t{1} << (3 * sideBits);
    if (rest >= (std::size_t{512} << 10) && mLevels >= kFineSideBits && sideBits < kFineSideBits &&
        mCoarseSolid * 4 < coarseCubes * 3) {
        const std::uint64_t solid = buildMap(lists, kFineSideBits, mFine);
        if (solid * 4 < (std::uint64_t{1} << (3 * kFineSideBits)) * 3) {
            mFineSideBits = kFineSideBits;
            mFineLevel = mLevels - kFineSideBits;
            mFineSolid = solid;
            if (rest >= (std::size_t{2} << 20))
                buildFineDistances();
        } else {
            mFine = {};
        }
    }
}

void OctreeSnapshot::buildFineDistances()
{
    // The cubes within distance d of a solid one are the solid ones grown
    // d times by one cube on every axis (a 3x3x3 dilation of the rows: x by
    // shifts, then y, then z); a cube gets the first d at which it is in.
    constexpr int kSide = 1 << kFineSideBits;
    const auto row = [](int y, int z) { return std::size_t((z << kFineSideBits) | y); };
    std::vector<std::uint64_t> in = mFine, before(in.size(), 0), grown(in.size()), wide(in.size());
    mFineDistance.assign(std::size_t{1} << (3 * kFineSideBits - 1),
                         std::uint8_t((kMaxFineDistance << 4) | kMaxFineDistance));
    // Cubes in the grown rows `in` and not in `before` are at distance d.
    const auto record = [&](int d) {
        for (std::size_t r = 0; r < in.size(); ++r)
            for (std::uint64_t bits = in[r] & ~before[r]; bits != 0; bits &= bits - 1) {
                const std::size_t i = std::size_t(__builtin_ctzll(bits)) | r << kFineSideBits;
                const int shift = int(i & 1u) * 4;
                std::uint8_t& b = mFineDistance[i >> 1];
                b = std::uint8_t((b & ~(15 << shift)) | (d << shift));
            }
        before = in;
    };
    record(0);
    for (int d = 1; d < kMaxFineDistance; ++d) {
        for (std::size_t i = 0; i < in.size(); ++i)
            wide[i] = in[i] | (in[i] << 1) | (in[i] >> 1);
        for (int z = 0; z < kSide; ++z)
            for (int y = 0; y < kSide; ++y)
                grown[row(y, z)] =
                    wide[row(y, z)] | (y > 0 ? wide[row(y - 1, z)] : 0) | (y + 1 < kSide ? wide[row(y + 1, z)] : 0);
        for (int z = 0; z < kSide; ++z)
            for (int y = 0; y < kSide; ++y)
                in[row(y, z)] =
                    grown[row(y, z)] | (z > 0 ? grown[row(y, z - 1)] : 0) | (z + 1 < kSide ? grown[row(y, z + 1)] : 0);
        record(d);
    }
}

void OctreeSnapshot::fillTable(int level, std::uint32_t idx, Index3 origin)
{
    const int b = mTop - mTableLevel, t = mTableLevel;
    const auto fillRegion = [&](Index3 o, int l, std::uint32_t entry) {
        const std::int64_t n = nodeSize(l - t); // table cells per axis
        for (std::int64_t z = 0; z < n; ++z)
            for (std::int64_t y = 0; y < n; ++y)
                for (std::int64_t x = 0; x < n; ++x)
                    mTable[std::size_t(((o.x >> t) + x) | (((o.y >> t) + y) << b) | (((o.z >> t) + z) << (2 * b)))] =
                        entry;
    };
    const std::uint64_t r = mWords[std::size_t(level)][idx];
    for (unsigned child = 0; child < 8; ++child) {
        const int cl = level - 1;
        const Index3 co = origin + childOffset(child, cl);
        const unsigned bit = 1u << child;
        if (fullMaskOf(r) & bit)
            fillRegion(co, cl, kTableSolid | std::uint32_t(cl));
        else if (!(childMaskOf(r) & bit))
            fillRegion(co, cl, std::uint32_t(cl));
        else if (cl == mTableLevel)
            mTable[std::size_t((co.x >> t) | ((co.y >> t) << b) | ((co.z >> t) << (2 * b)))] =
                kTablePartial | childSlot(r, child);
        else
            fillTable(cl, childSlot(r, child), co);
    }
}

void OctreeSnapshot::buildWide(const std::vector<std::vector<std::uint64_t>>& lists)
{
    // A wide node of level L gathers, in Morton order, the logical nodes of
    // level L - 2 below it (each one cell, partial or full) and the full
    // ones of level L - 1 (each 2x2x2 cells); the partial nodes of L - 2 are
    // numbered in list order, which is the order of the bricks (L = 4) or of
    // the wide nodes built one round before.
    const auto keyOf = [](std::uint64_t e) { return e & ~kFullBit; };
    const auto ancestorAt = [](std::uint64_t key, int level) {
        return 3 * level >= 63 ? std::uint64_t{0} : key & ~((std::uint64_t{1} << (3 * level)) - 1);
    };
    mWideTop = std::max(4, mTop + (mTop & 1));
    for (int level = 4; level <= mWideTop; level += 2) {
        const std::vector<std::uint64_t>& cells = lists[std::size_t(level - 2)];
        const std::vector<std::uint64_t>& halves = lists[std::size_t(level - 1)];
        std::vector<WideNode>& out = mWide[std::size_t(level)];
        std::size_t c = 0, h = 0;
        std::uint32_t stored = 0;
        const auto gather = [&](std::uint64_t key) {
            WideNode n;
            n.first = stored;
            for (; c < cells.size() && ancestorAt(keyOf(cells[c]), level) == key; ++c) {
                const std::uint64_t bit = std::uint64_t{1} << ((keyOf(cells[c]) >> (3 * (level - 2))) & 63u);
                n.occupied |= bit;
                if (cells[c] & kFullBit)
                    n.full |= bit;
                else
                    ++stored;
            }
            for (; h < halves.size() && ancestorAt(keyOf(halves[h]), level) == key; ++h)
                if (halves[h] & kFullBit) {
                    const unsigned octant = unsigned(keyOf(halves[h]) >> (3 * (level - 1))) & 7u;
                    n.occupied |= std::uint64_t{0xFF} << (8 * octant);
                    n.full |= std::uint64_t{0xFF} << (8 * octant);
                }
            out.push_back(n);
        };
        if (level == mWideTop) {
            gather(0);
            // The full root: no node below it is listed.
            if (level <= mTop && !lists[std::size_t(level)].empty() && (lists[std::size_t(level)][0] & kFullBit))
                out.back().occupied = out.back().full = ~std::uint64_t{0};
        } else {
            for (std::uint64_t e : lists[std::size_t(level)])
                if (!(e & kFullBit))
                    gather(e);
        }
        VOXTREE_ASSERT(c == cells.size() && h == halves.size());
    }
}

std::size_t OctreeSnapshot::wideBytes() const
{
    std::size_t n = 0;
    for (const std::vector<WideNode>& w : mWide)
        n += w.size() * sizeof(WideNode);
    return n;
}

std::size_t OctreeSnapshot::bytes() const
{
    std::size_t n = wideBytes() + (mCoarse.size() + mFine.size()) * sizeof(std::uint64_t) + mFineDistance.size();
    for (int level = 0; level <= kMaxLevels; ++level)
        n += mWords[std::size_t(level)].size() * sizeof(std::uint64_t) +
             mDensity[std::size_t(level)].size() * sizeof(float);
    return n;
}

namespace {

bool overlapsAny(std::span<const Box> regions, const Box& b)
{
    for (const Box& r : regions)
        if (overlaps(r, b))
            return true;
    return false;
}

Box cube(Index3 origin, int level)
{
    const std::int64_t s = nodeSize(level) - 1;
    return {origin, {origin.x + s, origin.y + s, origin.z + s}};
}

} // namespace

void OctreeSnapshot::forEachLeaf(std::span<const Box> regions, const std::function<void(const Leaf&)>& fn) const
{
    const std::uint64_t root = mWords[std::size_t(mTop)][0];
    if (childMaskOf(root) == 0 && fullMaskOf(root) == 0xFFu) { // the full root: a leaf itself
        if (overlapsAny(regions, cube({0, 0, 0}, mTop)))
            fn({mTop, {0, 0, 0}});
        return;
    }
    visitLeaves(mTop, 0, {0, 0, 0}, regions, fn);
}

void OctreeSnapshot::visitLeaves(int level, std::uint32_t idx, Index3 origin, std::span<const Box> regions,
                                 const std::function<void(const Leaf&)>& fn) const
{
    if (level == kBrickLevel) {
        const std::uint64_t brick = mWords[kBrickLevel][idx];
        for (unsigned sub = 0; sub < 8; ++sub) {
            const std::uint64_t bits = brick & kSubBlock[sub];
            const Index3 so = origin + childOffset(sub, 1);
            if (bits == 0 || !overlapsAny(regions, cube(so, 1)))
                continue;
            if (bits == kSubBlock[sub]) {
                fn({1, so});
                continue;
            }
            for (unsigned v = 0; v < 8; ++v) {
                const Index3 p = so + childOffset(v, 0);
                if (((brick >> brickBit(std::uint32_t(p.x), std::uint32_t(p.y), std::uint32_t(p.z))) & 1u) &&
                    overlapsAny(regions, {p, p}))
                    fn({0, p});
            }
        }
        return;
    }
    const std::uint64_t r = mWords[std::size_t(level)][idx];
    for (unsigned child = 0; child < 8; ++child) {
        const unsigned bit = 1u << child;
        if (!((childMaskOf(r) | fullMaskOf(r)) & bit))
            continue;
        const Index3 co = origin + childOffset(child, level - 1);
        if (!overlapsAny(regions, cube(co, level - 1)))
            continue;
        if (fullMaskOf(r) & bit)
            fn({level - 1, co});
        else
            visitLeaves(level - 1, childSlot(r, child), co, regions, fn);
    }
}

float OctreeSnapshot::density(Cursor& c, std::uint32_t x, std::uint32_t y, std::uint32_t z, int level) const
{
    VOXTREE_ASSERT(level >= 0 && level <= mLevels);
    prepare(c, x, y, z);
    const int stop = std::max(level, kBrickLevel);
    if (c.mValid > mTableLevel && stop <= mTableLevel) {
        // Through the table: it lays the path below its level, or finds the
        // point in a uniform node of its level or above.
        const Probe p = probe(c, x, y, z);
        if (c.mValid > mTableLevel)
            return p.solid ? 1.0f : 0.0f;
    }
    const int cached = c.mValid;
    // Path entries above the table level are not kept: coarse queries walk
    // from the root.
    int lvl = stop > mTableLevel ? mTop : std::max(cached, stop);
    std::uint32_t idx = lvl == mTop ? 0 : c.mIdx[std::size_t(lvl)];
    while (lvl > stop) {
        const std::uint64_t r = mWords[std::size_t(lvl)][idx];
        const unsigned child = childIndex(x, y, z, lvl - 1);
        if ((fullMaskOf(r) >> child) & 1u) {
            c.mValid = lvl;
            return 1.0f;
        }
        if (!((childMaskOf(r) >> child) & 1u)) {
            c.mValid = lvl;
            return 0.0f;
        }
        idx = childSlot(r, child);
        c.mIdx[std::size_t(--lvl)] = idx;
    }
    c.mValid = std::min(cached, lvl);
    if (lvl > kBrickLevel)
        return mDensity[std::size_t(lvl)][idx];
    const std::uint64_t brick = mWords[kBrickLevel][idx];
    switch (level) {
    case 2:
        return float(popcount64(brick)) / 64.0f;
    case 1:
        return float(popcount64(brick & kSubBlock[childIndex(x, y, z, 1)])) / 8.0f;
    default:
        return float((brick >> brickBit(x, y, z)) & 1u);
    }
}

} // namespace voxtree
