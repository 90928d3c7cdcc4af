#include "Brush.h"

#include <QCoreApplication>

#include <algorithm>

namespace voxtree::editor {

bool Brush::covers(Index3 d) const
{
    const std::int64_t r = radius;
    if (std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) > r)
        return false;
    if (shape == BrushShape::Cube)
        return true;
    return d.x * d.x + d.y * d.y + d.z * d.z <= r * r + r;
}

std::vector<Index3> Brush::footprint(const Octree& tree, Index3 centre) const
{
    const std::int64_t r = std::clamp(radius, 0, kMaxRadius);
    const std::int64_t side = tree.size();
    // The brush's box clipped to the grid, so a huge brush at a corner costs
    // only the part inside.
    const Index3 lo{std::max<std::int64_t>(centre.x - r, 0), std::max<std::int64_t>(centre.y - r, 0),
                    std::max<std::int64_t>(centre.z - r, 0)};
    const Index3 hi{std::min(centre.x + r, side - 1), std::min(centre.y + r, side - 1),
                    std::min(centre.z + r, side - 1)};
    std::vector<Index3> voxels;
    for (std::int64_t z = lo.z; z <= hi.z; ++z)
        for (std::int64_t y = lo.y; y <= hi.y; ++y)
            for (std::int64_t x = lo.x; x <= hi.x; ++x)
                if (covers(Index3{x, y, z} - centre))
                    voxels.push_back({x, y, z});
    return voxels;
}

QString Brush::shapeName(BrushShape shape)
{
    return shape == BrushShape::Cube ? QCoreApplication::translate("Brush", "Cube")
                                     : QCoreApplication::translate("Brush", "Sphere");
}

} // namespace voxtree::editor
