#pragma once
// Splits one polygon of a mesh file (OBJ, OFF, PLY and OM faces may have any
// number of corners) into triangles that cover exactly its area, with the
// polygon's own winding, so solid voxelization's winding numbers and the
// outward normals stay right.
//
// - Convex polygons (every turn the same way about the polygon's normal)
//   become a fan from corner 0, the usual split.
// - Concave simple polygons (an L, a star, a letter outline, a face with a
//   notch) are ear-clipped in the plane the polygon spans most. A fan would
//   cover area outside such a polygon and leave parts of it uncovered.
// - Self-intersecting, non-planar or degenerate polygons have no single
//   right answer: ear clipping is tried and, where no ear exists, a convex
//   corner is clipped anyway; the result says so (Fallback). A polygon of
//   zero vector area (a bow-tie, collinear corners) is fanned as Fallback; a
//   self-intersecting one that turns one way throughout (a pentagram) passes
//   as convex and is fanned.
//
// Every result has exactly n - 2 triangles for n >= 3 corners and uses only
// the polygon's corners (no new vertices). Cost is O(n^2) in the worst case,
// so polygons of more than kMaxEarClipCorners concave corners are fanned.

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace voxtree {

class PolygonTriangulator {
public:
    /// Corner triples, as positions in the polygon (0 .. n-1).
    using Corners = std::array<std::uint32_t, 3>;

    enum class Method {
        Triangle, ///< already a triangle
        Fan,      ///< convex (or collinear): a fan from corner 0
        EarClip,  ///< concave and simple: ear clipping found every ear
        Fallback, ///< self-intersecting, degenerate or too big: clipped where ears existed, fanned elsewhere
    };

    /// Polygons with more corners than this are fanned when concave.
    static constexpr std::size_t kMaxEarClipCorners = 20000;

    /// Appends n - 2 triangles for the n >= 3 corners (nothing for n < 3).
    static Method triangulate(std::span<const glm::dvec3> corners, std::vector<Corners>& out);
};

} // namespace voxtree
