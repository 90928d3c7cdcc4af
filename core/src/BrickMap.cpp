#include "BrickMap.h"

#include <algorithm>
#include <bit>

namespace voxtree {

BrickMap::BrickMap() = default;

void BrickMap::sortByKey(std::vector<Entry>& entries)
{
    const std::size_t n = entries.size();
    if (n < 256) {
        std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
        return;
    }
    std::uint64_t all = 0;
    for (const Entry& e : entries)
        all |= e.key;
    const int passes = (std::bit_width(all) + 7) / 8;
    std::vector<Entry> buffer(n);
    Entry* from = entries.data();
    Entry* to = buffer.data();
    for (int pass = 0; pass < passes; ++pass) {
        const int shift = 8 * pass;
        std::size_t count[257] = {};
        for (std::size_t i = 0; i < n; ++i)
            ++count[((from[i].key >> shift) & 0xFFu) + 1];
        for (int d = 0; d < 256; ++d)
            count[d + 1] += count[d];
        for (std::size_t i = 0; i < n; ++i)
            to[count[(from[i].key >> shift) & 0xFFu]++] = from[i];
        std::swap(from, to);
    }
    if (from != entries.data())
        entries.swap(buffer);
}

std::vector<BrickMap::Entry> BrickMap::takeSorted()
{
    std::vector<Entry> out;
    out.swap(mEntries);
    mCache.fill(CacheLine{});
    mLastRaw = kEmpty;
    sortByKey(out);
    // Or duplicates together and drop empty masks, in place.
    std::size_t w = 0;
    for (std::size_t i = 0; i < out.size();) {
        Entry e = out[i++];
        while (i < out.size() && out[i].key == e.key)
            e.mask |= out[i++].mask;
        if (e.mask != 0)
            out[w++] = e;
    }
    out.resize(w);
    return out;
}

std::vector<BrickMap::Entry> BrickMap::unite(std::vector<std::vector<Entry>>& lists)
{
    std::vector<Entry> all;
    for (std::vector<Entry>& l : lists) {
        if (all.empty()) {
            all.swap(l);
            continue;
        }
        std::vector<Entry> merged;
        merged.reserve(all.size() + l.size());
        std::size_t i = 0, j = 0;
        while (i < all.size() && j < l.size()) {
            if (all[i].key < l[j].key)
                merged.push_back(all[i++]);
            else if (l[j].key < all[i].key)
                merged.push_back(l[j++]);
            else
                merged.push_back({all[i].key, all[i++].mask | l[j++].mask});
        }
        merged.insert(merged.end(), all.begin() + std::ptrdiff_t(i), all.end());
        merged.insert(merged.end(), l.begin() + std::ptrdiff_t(j), l.end());
        all.swap(merged);
        std::vector<Entry>().swap(l);
    }
    return all;
}

} // namespace voxtree
