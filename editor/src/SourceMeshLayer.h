#pragma once
// View > Show Source Mesh: the mesh the scene was voxelized from, drawn
// translucent over the voxels in world coordinates, in a VtkView.
//
// Precision: vertices are stored in float relative to an anchor (the
// centre of the mesh's bounds), and the actor is placed at the anchor in
// double, as VoxelScene places its chunks, so a mesh far from the world
// origin lines up with its voxels without float drift.
//
// VTK stays in SourceMeshLayer.cpp. Hidden until setVisible(true).

#include <voxtree/TriangleMesh.h>

#include <memory>

namespace voxtree::editor {

class VtkView;

class SourceMeshLayer {
public:
    explicit SourceMeshLayer(VtkView& view);
    ~SourceMeshLayer();
    SourceMeshLayer(const SourceMeshLayer&) = delete;
    SourceMeshLayer& operator=(const SourceMeshLayer&) = delete;

    /// The mesh to draw; null (or an empty mesh) draws nothing.
    void setMesh(std::shared_ptr<const TriangleMesh> mesh);
    bool hasMesh() const;
    void setVisible(bool visible);
    bool isVisible() const;
    /// Triangles in the VTK geometry (0 without a mesh).
    std::size_t triangleCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace voxtree::editor
