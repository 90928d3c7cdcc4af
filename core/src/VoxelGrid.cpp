#include <voxtree/Error.h>
#include <voxtree/VoxelGrid.h>

namespace voxtree {

VoxelGrid::VoxelGrid(int levels, GridFrame frame) : mFrame(frame), mTree(levels) {}

std::optional<Index3> VoxelGrid::voxelAt(glm::dvec3 w) const
{
    const std::optional<Index3> local = mFrame.localIndex(w);
    if (!local || !mTree.inBounds(local->x, local->y, local->z))
        return std::nullopt;
    return local;
}

std::vector<Box> VoxelGrid::recentre(glm::dvec3 worldPosition, std::int64_t snapStep)
{
    if (snapStep < 1)
        throw Error(Error::Kind::InvalidArgument, "the recentre snap step must be at least one voxel");
    const std::optional<Index3> g = mFrame.globalIndex(worldPosition);
    if (!g)
        throw Error(Error::Kind::InvalidArgument, "cannot recentre on a non-finite or unreachable position");
    const std::int64_t half = mTree.size() / 2;
    const auto snap = [&](std::int64_t v) { return floorDiv(v - half, snapStep) * snapStep; };
    const Index3 target{snap(g->x), snap(g->y), snap(g->z)};
    return shiftWindow(target - mFrame.origin());
}

std::vector<Box> VoxelGrid::shiftWindow(Index3 delta)
{
    if (delta == Index3{})
        return {};
    GridFrame moved = mFrame;
    moved.shift(delta); // throws before anything changes

    const std::int64_t n = mTree.size();
    const Box all = mTree.bounds();
    Octree kept(mTree.levels());
    Octree::Cursor cursor;
    mTree.forEachLeaf([&](const Octree::Node& leaf) {
        const Box b = intersect({leaf.bounds.min - delta, leaf.bounds.max - delta}, all);
        if (b.empty())
            return;
        if (b.volume() == 1)
            kept.setSolid(cursor, b.min.x, b.min.y, b.min.z, true);
        else
            kept.fillBox(b);
    });
    mTree = std::move(kept);
    mFrame = moved;

    // The old window, in new local indices, is [-delta, n - delta). Peel off
    // the exposed slabs axis by axis so the boxes are disjoint.
    std::vector<Box> exposed;
    Box rest = all;
    const std::int64_t d[3] = {delta.x, delta.y, delta.z};
    for (int axis = 0; axis < 3 && !rest.empty(); ++axis) {
        auto lo = [&](Box& b) -> std::int64_t& { return axis == 0 ? b.min.x : axis == 1 ? b.min.y : b.min.z; };
        auto hi = [&](Box& b) -> std::int64_t& { return axis == 0 ? b.max.x : axis == 1 ? b.max.y : b.max.z; };
        const std::int64_t oldLo = -d[axis], oldHi = n - 1 - d[axis];
        if (oldHi < lo(rest) || oldLo > hi(rest)) {
            exposed.push_back(rest);
            rest = Box{};
            break;
        }
        if (oldLo > lo(rest)) {
            Box slab = rest;
            hi(slab) = oldLo - 1;
            exposed.push_back(slab);
            lo(rest) = oldLo;
        }
        if (oldHi < hi(rest)) {
            Box slab = rest;
            lo(slab) = oldHi + 1;
            exposed.push_back(slab);
            hi(rest) = oldHi;
        }
    }
    return exposed;
}

} // namespace voxtree
