#pragma once
// What MeshImporter read from one mesh file (or, summed, from a scene).

#include <voxtree/TriangleMesh.h>

#include <cstdint>
#include <string>

namespace voxtree {

struct ImportReport {
    std::string file;            ///< path as given
    std::string format;          ///< "obj", "off", "stl-ascii", "stl-binary", "ply-ascii", "ply-binary", "om"
    std::uint64_t vertices = 0;  ///< vertices read from the file
    std::uint64_t faces = 0;     ///< polygons the file declares (before triangulation and checks)
    std::uint64_t triangles = 0; ///< triangles kept, after triangulation and dropping degenerate ones
    /// Triangles (or whole faces) dropped as degenerate: repeated vertices,
    /// fewer than three distinct vertices, or exactly zero area.
    std::uint64_t degenerateTriangles = 0;
    /// Polygons with more than three vertices, split into triangles.
    std::uint64_t polygonsTriangulated = 0;
    /// Of those, concave ones split by ear clipping (a fan would have covered
    /// area outside them), and self-intersecting, non-planar or huge ones
    /// that have no single right split (see PolygonTriangulator).
    std::uint64_t concavePolygons = 0;
    std::uint64_t irregularPolygons = 0;
    /// Bounds in world space (after the transform).
    TriangleMesh::Bounds bounds;
    TriangleMesh::Topology topology;
    /// True when every position is exactly what the file holds: re-read in
    /// double, read by OpenMesh in double (OM), or stored in single
    /// precision by the file itself (binary STL). False when OpenMesh's
    /// single-precision hand-over rounded them (ASCII STL, OBJ/OFF/PLY files
    /// the importer could not re-read).
    bool positionsExact = false;

    bool watertight() const { return topology.watertight(); }
};

} // namespace voxtree
