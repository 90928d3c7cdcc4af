// Octree::fromSortedBricks: a tree built bottom-up from bricks in Morton
// order. One open node per storage level (the ancestors of the last brick)
// collects its children; when the next brick leaves a node, the node is
// packed into its parent (collapsing it if full), so every block of
// children is written once, in order, and the result is canonical.
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace voxtree {

namespace {

constexpr std::uint64_t kAllBits = ~std::uint64_t{0};

} // namespace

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
