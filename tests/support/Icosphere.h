// A triangulated sphere for the voxelizer's tests and benchmark: an
// icosahedron subdivided `levels` times (20 * 4^levels triangles, each
// split into four at its edges' midpoints), every vertex projected onto the
// sphere of `radius` around `centre`. Triangles wind outward; the mesh is
// closed and 2-manifold, so the solid voxelizer's inside tests apply.
#pragma once

#include <voxtree/TriangleMesh.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace voxtree::testing {

inline TriangleMesh icosphere(int levels, double radius, glm::dvec3 centre = glm::dvec3(0.0))
{
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<glm::dvec3> v{{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    std::vector<TriangleMesh::Triangle> f{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (auto& p : v)
        p = glm::normalize(p);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid; // an edge's midpoint vertex
        const auto middle = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            if (const auto it = mid.find(key); it != mid.end())
                return it->second;
            v.push_back(glm::normalize(v[a] + v[b]));
            return mid[key] = std::uint32_t(v.size() - 1);
        };
        std::vector<TriangleMesh::Triangle> g;
        g.reserve(f.size() * 4);
        for (const auto& tri : f) {
            const std::uint32_t a = middle(tri[0], tri[1]), b = middle(tri[1], tri[2]), c = middle(tri[2], tri[0]);
            g.push_back({tri[0], a, c});
            g.push_back({tri[1], b, a});
            g.push_back({tri[2], c, b});
            g.push_back({a, b, c});
        }
        f = std::move(g);
    }
    for (auto& p : v)
        p = centre + p * radius;
    return TriangleMesh(std::move(v), std::move(f));
}

} // namespace voxtree::testing
