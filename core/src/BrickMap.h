#pragma once
// Private to the voxelizer: a set of voxels kept as 4x4x4 bricks (one
// 64-bit mask each, bit layout of voxtree/Coord.h's brickBit) in an
// open-addressing hash table, then written into an Octree in Morton order
// so that the octree's cursor stays on one path and full aligned blocks of
// bricks go in as one fillBox.
//
// Limits: local voxel indices in [0, 2^21) per axis (an octree's range).
// Not thread-safe; one per thread.

#include <voxtree/Coord.h>
#include <voxtree/Octree.h>

#include <cstdint>
#include <vector>

namespace voxtree {

class BrickMap {
public:
    struct Entry {
        std::uint64_t key;  ///< Morton code of the brick coordinates
        std::uint64_t mask; ///< brickBit layout
    };

    BrickMap();

    void set(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        const std::uint64_t key = mortonBrick(x >> 2, y >> 2, z >> 2);
        const std::uint64_t bit = std::uint64_t{1} << brickBit(x, y, z);
        if (key == mLastKey) {
            mSlots[mLastSlot].mask |= bit;
            return;
        }
        orInto(key, bit);
    }
    /// Ors `mask` into the brick whose Morton key is `key`.
    void orInto(std::uint64_t key, std::uint64_t mask);

    std::size_t size() const { return mCount; }
    bool empty() const { return mCount == 0; }
    /// Bytes of the table.
    std::size_t bytes() const { return mSlots.size() * sizeof(Entry); }

    /// The bricks sorted by key (Morton order); empties the map.
    std::vector<Entry> takeSorted();

    /// Writes sorted bricks into `tree` (union).
    /// @throw Error(OutOfRange) for a brick outside the tree's grid.
    static void insert(Octree& tree, const std::vector<Entry>& sorted);

    static std::uint64_t mortonBrick(std::uint32_t bx, std::uint32_t by, std::uint32_t bz)
    {
        return spread(bx) | (spread(by) << 1) | (spread(bz) << 2);
    }
    static void brickOf(std::uint64_t key, std::uint32_t& bx, std::uint32_t& by, std::uint32_t& bz)
    {
        bx = compact(key);
        by = compact(key >> 1);
        bz = compact(key >> 2);
    }

private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

    static std::uint64_t spread(std::uint32_t v)
    {
        std::uint64_t x = v & 0x1FFFFFu; // 21 bits
        x = (x | (x << 32)) & 0x1F00000000FFFFull;
        x = (x | (x << 16)) & 0x1F0000FF0000FFull;
        x = (x | (x << 8)) & 0x100F00F00F00F00Full;
        x = (x | (x << 4)) & 0x10C30C30C30C30C3ull;
        x = (x | (x << 2)) & 0x1249249249249249ull;
        return x;
    }
    static std::uint32_t compact(std::uint64_t x)
    {
        x &= 0x1249249249249249ull;
        x = (x | (x >> 2)) & 0x10C30C30C30C30C3ull;
        x = (x | (x >> 4)) & 0x100F00F00F00F00Full;
        x = (x | (x >> 8)) & 0x1F0000FF0000FFull;
        x = (x | (x >> 16)) & 0x1F00000000FFFFull;
        x = (x | (x >> 32)) & 0x1FFFFFull;
        return std::uint32_t(x);
    }
    std::size_t slotOf(std::uint64_t key) const { return std::size_t((key * 0x9E3779B97F4A7C15ull) >> mShift); }
    void grow();

    std::vector<Entry> mSlots;
    std::size_t mCount = 0;
    int mShift = 64 - 10;
    std::uint64_t mLastKey = kEmpty;
    std::size_t mLastSlot = 0;
};

} // namespace voxtree
