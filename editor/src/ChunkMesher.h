#pragma once
// The exposed faces of one chunk of an octree's voxels, as plain arrays (no
// Qt, no VTK): what VoxelScene turns into one VTK actor per chunk.
//
// A face of a solid voxel is exposed when the voxel across it is empty or
// outside the grid. A chunk is the 32^3 block of voxels under one node of
// level kChunkLevel, so an edit of voxel v changes the faces of v's chunk
// and, when v lies on a chunk border, of the chunks across that border only
// (affectedChunks); nothing else has to be rebuilt. With ambient occlusion
// shown, an edit also changes the AO of faces up to
// AmbientOcclusion::influenceRadius() away: chunksNear lists those chunks.

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Octree.h>

#include <cstdint>
#include <span>
#include <vector>

namespace voxtree::editor {

/// The faces as polygons (VTK cells), counter-clockwise seen from outside
/// the voxels. Positions are in voxel units relative to the chunk's minimum
/// corner: small integers, exact in float whatever the
/// grid's place in the world.
///
/// Plain (no AO): the exposed faces of each slice are merged greedily into
/// rectangles (rows first, then rows of equal runs stacked), so a flat wall
/// is a few cells, not one per voxel. Each rectangle is cut into triangles
/// so that no vertex of any cell lies inside another cell's edge, in this
/// chunk or across a chunk border: the rectangle's edges carry every corner
/// of the chunk's other rectangles that lies on them, and edges in a chunk
/// border plane carry every lattice point. The surface is watertight (no
/// T-junctions, so no cracks along silhouettes), and the cells tile the
/// exposed faces exactly, without overlap.
///
/// With AO: one unit quad per face (faces differ in shade), its 4 vertices
/// consecutive and in the order of the face's template (vertex 0 is the
/// voxel's minimum corner, moved by one along a positive normal).
struct ChunkMesh {
    std::vector<float> points;  ///< xyz per vertex
    std::vector<float> normals; ///< xyz per vertex, its cell's outward normal
    /// Vertex indices, `cornersPerCell` per cell: 3 (triangles) when plain,
    /// 4 (unit quads) with AO.
    std::vector<std::uint32_t> cells;
    int cornersPerCell = 3;
    /// One per cell when built with an AmbientOcclusion (else empty): the
    /// face's AO value in [0, 1], exactly AmbientOcclusion::value(); for a
    /// face the AO does not know (values computed before an edit, their
    /// update not applied yet) a stand-in from known faces of the same place
    /// (the face it covered or uncovered, else the faces around the empty
    /// cell it faces), else 1.
    std::vector<float> shades;
    /// Exposed voxel faces the cells cover.
    std::uint64_t faces = 0;

    std::size_t cellCount() const { return cells.size() / std::size_t(cornersPerCell); }
    /// Triangles the GPU draws (a quad is two).
    std::size_t triangleCount() const { return cellCount() * std::size_t(cornersPerCell - 2); }
    std::uint64_t faceCount() const { return faces; }
    bool empty() const { return cells.empty(); }
};

class ChunkMesher {
public:
    static constexpr int kChunkLevel = 5;
    static constexpr std::int64_t kChunkSize = nodeSize(kChunkLevel); ///< voxels per axis
    static_assert(kChunkSize + 2 <= 64, "a padded chunk row must fit a 64-bit mask");

    /// Chunk coordinates of local voxel v (v inside the grid).
    static constexpr Index3 chunkOf(Index3 v) { return {v.x >> kChunkLevel, v.y >> kChunkLevel, v.z >> kChunkLevel}; }
    /// Local index of the minimum voxel of `chunk`.
    static constexpr Index3 chunkOrigin(Index3 chunk)
    {
        return {chunk.x * kChunkSize, chunk.y * kChunkSize, chunk.z * kChunkSize};
    }
    /// The chunks whose exposed faces can change when voxel v changes: v's
    /// own and, on each axis where v lies on its chunk's border, the chunk
    /// across that border (inside the grid). At most 4.
    static std::vector<Index3> affectedChunks(const Octree& tree, Index3 v);

    /// The chunks (inside the grid) that hold a voxel within Chebyshev
    /// distance `radius` of one of the `boxes` (local indices, inclusive).
    static std::vector<Index3> chunksNear(const Octree& tree, std::span<const Box> boxes, std::int64_t radius);

    /// Builds the exposed faces of the solid voxels of `chunk` (clipped to
    /// the grid). Reads the chunk and a one-voxel border with `cursor`.
    /// With `ao`, also each face's shade (ChunkMesh::shades); the AO face
    /// index is the order of the faces here (+x, -x, +y, -y, +z, -z).
    static ChunkMesh build(const Octree& tree, Octree::Cursor& cursor, Index3 chunk,
                           const AmbientOcclusion* ao = nullptr);
    /// Exposed faces of the chunk without building them (same rule).
    static std::uint64_t countFaces(const Octree& tree, Octree::Cursor& cursor, Index3 chunk);
};

} // namespace voxtree::editor
