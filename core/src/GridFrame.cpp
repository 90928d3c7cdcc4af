#include <voxtree/Error.h>
#include <voxtree/GridFrame.h>

#include <cmath>
#include <sstream>

namespace voxtree {

namespace {

void checkOrigin(Index3 o)
{
    const auto bad = [](std::int64_t v) { return v > GridFrame::kMaxOrigin || v < -GridFrame::kMaxOrigin; };
    if (bad(o.x) || bad(o.y) || bad(o.z)) {
        std::ostringstream s;
        s << "grid origin (" << o.x << ", " << o.y << ", " << o.z << ") voxels is too far from the world origin"
          << " (at most " << GridFrame::kMaxOrigin << " voxels per axis); use bigger voxels";
        throw Error(Error::Kind::OutOfRange, s.str());
    }
}

} // namespace

GridFrame::GridFrame(double voxelSize, Index3 origin) : mVoxelSize(voxelSize), mOrigin(origin)
{
    if (!(voxelSize >= kMinVoxelSize && voxelSize <= kMaxVoxelSize)) {
        std::ostringstream s;
        s << "voxel size " << voxelSize << " m is outside the supported range [" << kMinVoxelSize << ", "
          << kMaxVoxelSize << "] m";
        throw Error(Error::Kind::InvalidArgument, s.str());
    }
    checkOrigin(origin);
}

GridFrame GridFrame::snapped(double voxelSize, glm::dvec3 worldOrigin)
{
    const GridFrame unit(voxelSize, {0, 0, 0});
    const std::optional<Index3> g = unit.globalIndex(worldOrigin);
    if (!g) {
        std::ostringstream s;
        s << "grid origin (" << worldOrigin.x << ", " << worldOrigin.y << ", " << worldOrigin.z
          << ") m is not a finite position within reach of " << voxelSize << " m voxels";
        throw Error(Error::Kind::InvalidArgument, s.str());
    }
    return GridFrame(voxelSize, *g);
}

std::optional<Index3> GridFrame::globalIndex(glm::dvec3 w) const
{
    const auto x = worldToIndex(w.x, mVoxelSize);
    const auto y = worldToIndex(w.y, mVoxelSize);
    const auto z = worldToIndex(w.z, mVoxelSize);
    if (!x || !y || !z)
        return std::nullopt;
    return Index3{*x, *y, *z};
}

std::optional<Index3> GridFrame::localIndex(glm::dvec3 w) const
{
    const std::optional<Index3> g = globalIndex(w);
    if (!g)
        return std::nullopt;
    return toLocal(*g);
}

glm::dvec3 GridFrame::voxelMin(Index3 local) const
{
    const Index3 g = toGlobal(local);
    return {indexToWorldMin(g.x, mVoxelSize), indexToWorldMin(g.y, mVoxelSize), indexToWorldMin(g.z, mVoxelSize)};
}

glm::dvec3 GridFrame::voxelCentre(Index3 local) const
{
    const Index3 g = toGlobal(local);
    return {indexToWorldCentre(g.x, mVoxelSize), indexToWorldCentre(g.y, mVoxelSize),
            indexToWorldCentre(g.z, mVoxelSize)};
}

void GridFrame::shift(Index3 delta)
{
    const Index3 moved = mOrigin + delta;
    checkOrigin(moved);
    mOrigin = moved;
}

} // namespace voxtree
