// Octree::encode / Octree::decode: the canonical preorder byte stream stored
// in a project file's TREE section (format documented in ProjectFile.h).
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <string>

namespace voxtree {

namespace {

[[noreturn]] void bad(const std::string& why)
{
    throw Error(Error::Kind::Format, "octree data " + why);
}

} // namespace

std::vector<std::uint8_t> Octree::encode() const
{
    std::vector<std::uint8_t> out;
    out.reserve(bytes());
    const std::function<void(Slot, int, bool)> put = [&](Slot s, int level, bool isRoot) {
        if (!isRoot && s.state != State::Partial)
            return; // full and empty children are bits of their parent
        if (level == 2) {
            for (int i = 0; i < 8; ++i)
                out.push_back(std::uint8_t(s.word >> (8 * i)));
            return;
        }
        const std::uint64_t r = isRoot ? pool(mTop)[0] : s.word;
        out.push_back(std::uint8_t(childMaskOf(r)));
        out.push_back(std::uint8_t(fullMaskOf(r)));
        std::array<Slot, 8> kids;
        unpack({State::Partial, r}, level, kids);
        for (const Slot& k : kids)
            put(k, level - 1, false);
    };
    put(rootSlot(), mTop, true);
    return out;
}

Octree Octree::decode(int levels, std::span<const std::uint8_t> data)
{
    Octree t(levels);
    const Box grid = t.bounds();
    std::size_t at = 0;
    const auto need = [&](std::size_t n) {
        if (data.size() - at < n)
            bad("is truncated at byte " + std::to_string(at));
    };
    const std::function<Slot(int, Index3, bool)> parse = [&](int level, Index3 origin, bool isRoot) -> Slot {
        if (level == 2) {
            need(8);
            std::uint64_t w = 0;
            for (int i = 0; i < 8; ++i)
                w |= std::uint64_t(data[at + std::size_t(i)]) << (8 * i);
            at += 8;
            if (w == 0 || w == ~std::uint64_t{0})
                bad("has an empty or full brick stored at byte " + std::to_string(at - 8));
            for (unsigned bit = 0; bit < 64; ++bit)
                if (((w >> bit) & 1u) && !grid.contains(origin + brickBitOffset(bit)))
                    bad("has a voxel outside the grid");
            return {State::Partial, w};
        }
        need(2);
        const unsigned cm = data[at], fm = data[at + 1];
        at += 2;
        if ((cm & fm) != 0)
            bad("has a node that is both full and partial at byte " + std::to_string(at - 2));
        if (!isRoot && cm == 0 && (fm == 0 || fm == 0xFFu))
            bad("has a redundant node at byte " + std::to_string(at - 2));
        std::array<Slot, 8> kids;
        const std::int64_t childSize = nodeSize(level - 1);
        for (unsigned i = 0; i < 8; ++i) {
            const Index3 o = origin + childOffset(i, level - 1);
            const Box region{o, {o.x + childSize - 1, o.y + childSize - 1, o.z + childSize - 1}};
            if ((fm >> i) & 1u) {
                if (!grid.contains(region))
                    bad("has a full node outside the grid");
                kids[i] = {State::Full, 0};
            } else if ((cm >> i) & 1u) {
                if (!overlaps(grid, region))
                    bad("has a node outside the grid");
                kids[i] = parse(level - 1, o, false);
            } else {
                kids[i] = {State::Empty, 0};
            }
        }
        return t.pack(level, kids);
    };
    const Slot root = parse(t.mTop, {0, 0, 0}, true);
    if (at != data.size())
        bad("has " + std::to_string(data.size() - at) + " unexpected bytes at its end");
    t.setRoot(root);
    t.recount();
    return t;
}

} // namespace voxtree
