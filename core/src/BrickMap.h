#pragma once
// Private to the voxelizer: a set of voxels kept as 4x4x4 bricks (one
// 64-bit mask each, bit layout of voxtree/Coord.h's brickBit), gathered as
// an append-only list of (Morton key, mask) pairs. A small direct-mapped
// cache of recently touched bricks folds most repeated writes into the
// entry already in the list, so writes stay sequential in memory; the list
// may still name a brick more than once, and takeSorted() radix-sorts it
// and ors the duplicates together. The sorted bricks then go into an
// Octree in one bottom-up pass (Octree::fromSortedBricks).
//
// Limits: local voxel indices in [0, 2^21) per axis (an octree's range).
// Not thread-safe; one per thread.

#include <voxtree/Coord.h>
#include <voxtree/Octree.h>

#include <array>
#include <cstdint>
#include <vector>

namespace voxtree {

class BrickMap {
public:
    /// key: Morton code of the brick coordinates; mask: brickBit layout.
    using Entry = Octree::Brick;

    BrickMap();

    void set(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        const std::uint64_t raw = std::uint64_t(x >> 2) | (std::uint64_t(y >> 2) << 21) | (std::uint64_t(z >> 2) << 42);
        const std::uint64_t bit = std::uint64_t{1} << brickBit(x, y, z);
        if (raw == mLastRaw) {
            mEntries[mLastEntry].mask |= bit;
            return;
        }
        add(mortonBrick(x >> 2, y >> 2, z >> 2), bit);
        mLastRaw = raw;
    }
    /// Ors `mask` into the brick whose Morton key is `key`.
    void orInto(std::uint64_t key, std::uint64_t mask)
    {
        mLastRaw = kEmpty;
        add(key, mask);
    }

    /// Entries in the list (a brick may be counted more than once).
    std::size_t size() const { return mEntries.size(); }
    bool empty() const { return mEntries.empty(); }
    /// Bytes of the list.
    std::size_t bytes() const { return mEntries.capacity() * sizeof(Entry); }

    /// The distinct non-empty bricks sorted by key (Morton order); empties the map.
    std::vector<Entry> takeSorted();

    /// Sorts `entries` by key (a stable LSD radix sort over the key bits in use).
    static void sortByKey(std::vector<Entry>& entries);
    /// The union of lists each sorted by distinct keys (as takeSorted()
    /// makes), sorted by distinct keys; empties the inputs.
    static std::vector<Entry> unite(std::vector<std::vector<Entry>>& lists);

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
    void add(std::uint64_t key, std::uint64_t mask)
    {
        CacheLine& c = mCache[std::size_t((key * 0x9E3779B97F4A7C15ull) >> (64 - kCacheLog2))];
        if (c.key != key) {
            c.key = key;
            c.entry = mEntries.size();
            mEntries.push_back({key, 0});
        }
        mEntries[c.entry].mask |= mask;
        mLastEntry = c.entry;
    }

    static constexpr int kCacheLog2 = 12;
    struct CacheLine {
        std::uint64_t key = kEmpty; ///< Morton key, or kEmpty
        std::size_t entry = 0;      ///< its entry in mEntries
    };

    std::vector<Entry> mEntries;
    std::array<CacheLine, std::size_t{1} << kCacheLog2> mCache{};
    std::uint64_t mLastRaw = kEmpty; ///< packed brick coordinates of mEntries[mLastEntry]
    std::size_t mLastEntry = 0;
};

} // namespace voxtree
