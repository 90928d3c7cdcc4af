// Octree::fromSortedBricks: a tree built bottom-up from bricks in Morton
// order (and Octree::setSolid(span), which sorts voxels into such bricks). One open node per storage level (the
// ancestors of the last brick) collects its children; when the next brick leaves a node, the node is packed into its
// parent (collapsing it if full), so every block of children is written once, in order, and the result is canonical.
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace voxtree {

namespace {

constexpr std::uint64_t kAllBits = ~std::uint64_t{0};

/// Brick bit (brickBit layout) of the voxel whose Morton key ends in these
/// 6 bits (x0 y0 z0 x1 y1 z1 from the lowest).
constexpr std::array<std::uint8_t, 64> kMortonToBrickBit = [] {
    std::array<std::uint8_t, 64> t{};
    for (unsigned m = 0; m < 64; ++m) {
        const unsigned x = (m & 1u) | ((m >> 2) & 2u), y = ((m >> 1) & 1u) | ((m >> 3) & 2u),
                       z = ((m >> 2) & 1u) | ((m >> 4) & 2u);
        t[m] = std::uint8_t(brickBit(x, y, z));
    }
    return t;
}();
static_assert(kMortonToBrickBit[std::size_t(mortonKey(1, 2, 3))] == brickBit(1, 2, 3));
static_assert(kMortonToBrickBit[std::size_t(mortonKey(3, 0, 2))] == brickBit(3, 0, 2));

/// Sorts keys below 2^bits in place (least significant digit radix sort,
/// 11-bit digits; `scratch` is resized to keys.size()).
/// Scratch words: not zeroed, and on huge pages from 2 MiB on (NodePool.h).
using Words = std::vector<std::uint64_t, PoolAllocator<std::uint64_t>>;

void radixSort(Words& keys, Words& scratch, int bits)
{
    constexpr int kDigit = 11;
    constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
    scratch.resize(keys.size());
    std::vector<std::size_t> count(kBuckets);
    for (int shift = 0; shift < bits; shift += kDigit) {
        std::fill(count.begin(), count.end(), 0);
        for (const std::uint64_t k : keys)
            ++count[(k >> shift) & (kBuckets - 1)];
        std::size_t sum = 0;
        for (std::size_t& c : count)
            sum += std::exchange(c, sum);
        for (const std::uint64_t k : keys)
            scratch[count[(k >> shift) & (kBuckets - 1)]++] = k;
        keys.swap(scratch);
    }
}

} // namespace

void Octree::setSolid(std::span<const Index3> voxels)
{
    if (voxels.empty())
        return;
    Words keys(voxels.size()), scratch;
    for (std::size_t i = 0; i < voxels.size(); ++i) {
        const Index3 v = voxels[i];
        if (!inBounds(v.x, v.y, v.z))
            throw Error(Error::Kind::OutOfRange, "voxel (" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " +
                                                     std::to_string(v.z) + ") is outside the grid [0, " +
                                                     std::to_string(size()) + ") on each axis");
        keys[i] = mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z));
    }
    radixSort(keys, scratch, 3 * mLevels);
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
        distinct += i == 0 || (keys[i] >> 6) != (keys[i - 1] >> 6);
    std::vector<Brick> bricks;
    bricks.reserve(distinct);
    for (const std::uint64_t k : keys) {
        const std::uint64_t bit = std::uint64_t{1} << kMortonToBrickBit[k & 63u];
        if (!bricks.empty() && bricks.back().key == k >> 6)
            bricks.back().mask |= bit;
        else
            bricks.push_back({k >> 6, bit});
    }
    Words().swap(keys);
    Words().swap(scratch);
    Octree built = fromSortedBricks(mLevels, bricks);
    std::vector<Brick>().swap(bricks);
    if (empty()) {
        // Nothing to merge with: take the built tree, keeping this tree's budget.
        if (double(built.reservedBytes()) > double(mBudget))
            overBudget(double(built.reservedBytes()), "setting these voxels");
        const std::size_t budget = mBudget;
        *this = std::move(built);
        mBudget = budget;
    } else {
        merge(built);
    }
}

Octree Octree::fromSortedBricks(int levels, std::span<const Brick> bricks)
{
    Octree tree(levels);
    const int top = tree.mTop;
    // Keys of bricks inside the grid: below 8^(levels - 2); trees of 1-2
    // levels hold only brick 0, clipped to the grid.
    const std::uint64_t keyEnd = levels >= 3 ? std::uint64_t{1} << (3 * (levels - kBrickLevel)) : 1;
    const std::uint64_t clipMask = levels >= 3 ? kAllBits : brickMask(tree.bounds(), {0, 0, 0});
    // Storage bound: at most one word per brick at each level below the
    // root, and no more than the level can hold.
    double words = 0;
    for (int level = kBrickLevel; level < top; ++level)
        words += std::min(double(bricks.size()), std::exp2(3.0 * double(top - level)));
    if (words * sizeof(std::uint64_t) > double(tree.mBudget))
        tree.overBudget(words * sizeof(std::uint64_t), "building this octree");
    tree.pool(kBrickLevel).reserve(bricks.size());

    struct Open {
        std::uint64_t prefix = 0; ///< key >> 3 (level - 2) of the node
        bool open = false;
        std::array<Slot, 8> kids{};
    };
    std::array<Open, kMaxLevels + 1> open{};
    // Packs the open node at `level` into its parent's children.
    const auto close = [&](int level) {
        Open& o = open[std::size_t(level)];
        const Slot s = tree.pack(level, o.kids);
        open[std::size_t(level + 1)].kids[o.prefix & 7u] = s;
        o.open = false;
    };
    std::uint64_t solid = 0;
    std::uint64_t previous = 0;
    for (std::size_t i = 0; i < bricks.size();) {
        const std::uint64_t key = bricks[i].key;
        if (key < previous)
            throw Error(Error::Kind::InvalidArgument, "bricks for a bulk build must be sorted by key");
        std::uint64_t mask = 0;
        for (; i < bricks.size() && bricks[i].key == key; ++i)
            mask |= bricks[i].mask;
        previous = key;
        if (mask == 0)
            continue;
        if (key >= keyEnd || (mask & ~clipMask) != 0)
            throw Error(Error::Kind::OutOfRange, "brick " + std::to_string(key) + " has voxels outside the grid of " +
                                                     std::to_string(levels) + " levels");
        // Close the open nodes this brick is not in, lowest first.
        for (int level = kBrickLevel + 1; level < top; ++level) {
            const Open& o = open[std::size_t(level)];
            if (!o.open || o.prefix == key >> (3 * (level - kBrickLevel)))
                break;
            close(level);
        }
        for (int level = top; level > kBrickLevel; --level) {
            Open& o = open[std::size_t(level)];
            if (o.open)
                continue;
            o.open = true;
            o.prefix = key >> (3 * (level - kBrickLevel));
            o.kids.fill(Slot{});
        }
        open[kBrickLevel + 1].kids[key & 7u] = mask == kAllBits ? Slot{State::Full, 0} : Slot{State::Partial, mask};
        solid += std::uint64_t(std::popcount(mask));
    }
    if (solid == 0)
        return tree;
    for (int level = kBrickLevel + 1; level < top; ++level)
        close(level);
    tree.setRoot(tree.pack(top, open[std::size_t(top)].kids));
    tree.mSolid = solid;
    return tree;
}

} // namespace voxtree
