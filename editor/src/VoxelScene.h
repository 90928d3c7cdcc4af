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

#include <voxtree/VoxelGrid.h>

#include <cstdint>
#include <memory>
#include <span>

namespace voxtree::editor {

class VtkView;

class VoxelScene {
public:
    explicit VoxelScene(VtkView& view);
    ~VoxelScene();
    VoxelScene(const VoxelScene&) = delete;
    VoxelScene& operator=(const VoxelScene&) = delete;

    /// Drops every actor and builds the geometry of the whole grid.
    void rebuildAll(const VoxelGrid& grid);
    /// Rebuilds the chunks whose faces the changed voxels may have changed.
    void update(const VoxelGrid& grid, std::span<const Index3> changed);

    /// Actors holding voxel faces (non-empty chunks).
    std::size_t chunkCount() const;
    /// Exposed faces drawn (two triangles each).
    std::uint64_t faceCount() const;
    /// Chunks rebuilt by the last rebuildAll or update.
    std::size_t lastRebuiltChunks() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace voxtree::editor
