#include "BrickMap.h"

#include <algorithm>
#include <bit>

namespace voxtree {

namespace {

/// Smallest aligned block of full bricks worth one fillBox: Octree::fillBox
/// recounts the whole tree, so it only pays for big blocks (8^3 bricks =
/// 32^3 voxels); smaller ones go in voxel by voxel through the cursor.
constexpr int kMinFillBlockLog8 = 3;

} // namespace

BrickMap::BrickMap() : mSlots(std::size_t{1} << 10, Entry{kEmpty, 0}) {}

void BrickMap::orInto(std::uint64_t key, std::uint64_t mask)
{
    if ((mCount + 1) * 2 > mSlots.size())
        grow();
    const std::size_t m = mSlots.size() - 1;
    std::size_t s = slotOf(key);
    while (true) {
        Entry& e = mSlots[s];
        if (e.key == key) {
            e.mask |= mask;
            break;
        }
        if (e.key == kEmpty) {
            e = {key, mask};
            ++mCount;
            break;
        }
        s = (s + 1) & m;
    }
    mLastKey = key;
    mLastSlot = s;
}

void BrickMap::grow()
{
    std::vector<Entry> old(mSlots.size() * 2, Entry{kEmpty, 0});
    old.swap(mSlots);
    --mShift;
    const std::size_t m = mSlots.size() - 1;
    for (const Entry& e : old) {
        if (e.key == kEmpty)
            continue;
        std::size_t s = slotOf(e.key);
        while (mSlots[s].key != kEmpty)
            s = (s + 1) & m;
        mSlots[s] = e;
    }
    mLastKey = kEmpty;
}

std::vector<BrickMap::Entry> BrickMap::takeSorted()
{
    std::vector<Entry> out;
    out.reserve(mCount);
    for (const Entry& e : mSlots)
        if (e.key != kEmpty && e.mask != 0)
            out.push_back(e);
    std::vector<Entry>(std::size_t{1} << 10, Entry{kEmpty, 0}).swap(mSlots);
    mShift = 64 - 10;
    mCount = 0;
    mLastKey = kEmpty;
    std::sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
    return out;
}

void BrickMap::insert(Octree& tree, const std::vector<Entry>& sorted)
{
    Octree::Cursor cursor;
    const std::size_t n = sorted.size();
    for (std::size_t i = 0; i < n;) {
        const Entry& e = sorted[i];
        std::uint32_t bx, by, bz;
        brickOf(e.key, bx, by, bz);
        if (e.mask == ~std::uint64_t{0}) {
            // Largest aligned block of 8^k consecutive full bricks from here.
            int k = 0;
            while (true) {
                const std::uint64_t span = std::uint64_t{1} << (3 * (k + 1));
                if (e.key % span != 0 || i + span > n || sorted[i + span - 1].key != e.key + span - 1)
                    break;
                bool full = true;
                for (std::size_t j = i + (std::size_t{1} << (3 * k)); j < i + span && full; ++j)
                    full = sorted[j].mask == ~std::uint64_t{0};
                if (!full)
                    break;
                ++k;
            }
            if (k >= kMinFillBlockLog8) {
                const std::int64_t side = std::int64_t{4} << k;
                const Index3 lo{std::int64_t(bx) * 4, std::int64_t(by) * 4, std::int64_t(bz) * 4};
                tree.fillBox({lo, {lo.x + side - 1, lo.y + side - 1, lo.z + side - 1}});
                i += std::size_t{1} << (3 * k);
                continue;
            }
        }
        const std::int64_t x0 = std::int64_t(bx) * 4, y0 = std::int64_t(by) * 4, z0 = std::int64_t(bz) * 4;
        for (std::uint64_t m = e.mask; m != 0; m &= m - 1) {
            const unsigned bit = unsigned(std::countr_zero(m));
            tree.setSolid(cursor, x0 + (bit & 3u), y0 + ((bit >> 2) & 3u), z0 + ((bit >> 4) & 3u), true);
        }
        ++i;
    }
}

} // namespace voxtree
