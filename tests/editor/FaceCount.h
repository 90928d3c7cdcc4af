#pragma once
// The editor tests' independent count of a tree's exposed voxel faces (a
// solid voxel's face whose neighbour is empty; outside the grid counts as
// empty): every solid voxel's six neighbours, by brute force.

#include <voxtree/Octree.h>

#include <cstdint>

namespace voxtree::editor::test {

inline std::uint64_t bruteForceExposedFaces(const Octree& tree)
{
    std::uint64_t faces = 0;
    tree.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
        faces += !tree.isSolid(x + 1, y, z) + !tree.isSolid(x - 1, y, z) + !tree.isSolid(x, y + 1, z) +
                 !tree.isSolid(x, y - 1, z) + !tree.isSolid(x, y, z + 1) + !tree.isSolid(x, y, z - 1);
    });
    return faces;
}

} // namespace voxtree::editor::test
