#pragma once
// The voxels as VTK actors in a VtkView: one actor per non-empty chunk of
// 32^3 voxels holding that chunk's exposed faces (ChunkMesher), plus the
// outline of the grid. update() rebuilds only the chunks an edit can have
// changed (ChunkMesher::affectedChunks); rebuildAll() after a new scene.
//
// Geometry is in chunk-local voxel units (exact in float); each actor is
// placed by its chunk's world position and scaled by the voxel size, both in
// double, so a grid far from the world origin draws without float drift in
// its vertices.
//
// VTK stays in VoxelScene.cpp; actors are removed with the view's context
// current, so their GL objects are released in the right context.
//
// Ambient occlusion: given an AmbientOcclusion (computed for the grid's
// tree), every face is coloured by its AO value through one shared lookup
// table (0 = dark, 1 = the plain voxel colour); without one the faces have
// the plain colour and the look is exactly the one without AO. The scene
// keeps no pointer to the AO: each call that builds chunks gets it.

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/VoxelGrid.h>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace voxtree::editor {

class VtkView;

class VoxelScene {
public:
    explicit VoxelScene(VtkView& view);
    ~VoxelScene();
    VoxelScene(const VoxelScene&) = delete;
    VoxelScene& operator=(const VoxelScene&) = delete;

    /// Drops every actor and builds the geometry of the whole grid, shaded
    /// by `ao` when given.
    void rebuildAll(const VoxelGrid& grid, const AmbientOcclusion* ao = nullptr);
    /// Rebuilds the chunks whose faces the changed voxels may have changed.
    void update(const VoxelGrid& grid, std::span<const Index3> changed, const AmbientOcclusion* ao = nullptr);
    /// Rebuilds the non-empty chunks within `radius` voxels of the boxes
    /// (after an AO update: AmbientOcclusion::influenceRadius()).
    void updateNear(const VoxelGrid& grid, std::span<const Box> boxes, std::int64_t radius, const AmbientOcclusion* ao);

    /// The AO value every drawn face carries, read back from the actors'
    /// data (key = Morton key of the local voxel), in AmbientOcclusion's
    /// canonical order; empty when the scene is drawn without AO. For tests
    /// and checks: O(faces).
    std::vector<AmbientOcclusion::Face> shownShades() const;
    /// True when the chunks are drawn with AO shades.
    bool shaded() const;

    /// Actors holding voxel faces (non-empty chunks).
    std::size_t chunkCount() const;
    /// Exposed voxel faces drawn.
    std::uint64_t faceCount() const;
    /// Triangles drawn for them: plain, greedy rectangles cut without
    /// T-junctions (ChunkMesh), usually far fewer than faces; AO-shaded, two
    /// per face.
    std::uint64_t triangleCount() const;
    /// Chunks rebuilt by the last rebuildAll or update.
    std::size_t lastRebuiltChunks() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace voxtree::editor
