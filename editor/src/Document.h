#pragma once
// The open scene: a voxtree::Project (voxels, grid frame, metadata), the
// file it came from, and the one way to edit its voxels (apply), which
// every undo command goes through. Views follow it through its signals.
//
// It also keeps the mesh the scene was last voxelized from (Import Mesh),
// for View > Show Source Mesh; the mesh's path is in the project's metadata
// under kSourceMeshKey, so a reopened project can read the mesh again.
//
// The undo stack is not here: MainWindow owns it (one per window), and the
// commands on it hold a reference to this document.

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/ProjectFile.h>
#include <voxtree/Raycaster.h>
#include <voxtree/TriangleMesh.h>

#include <QObject>
#include <QString>
#include <QStringList>

#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace voxtree::editor {

/// One voxel set to a state; `solid` is the new state (commands record only
/// changes that differ from the current state, so the inverse is !solid).
struct VoxelChange {
    Index3 voxel;
    bool solid = true;
    friend bool operator==(const VoxelChange&, const VoxelChange&) = default;
};

class Document : public QObject {
    Q_OBJECT
public:
    explicit Document(QObject* parent = nullptr);
    ~Document() override;

    const Project& project() const { return mProject; }
    const VoxelGrid& grid() const { return mProject.grid; }
    const Octree& tree() const { return mProject.grid.tree(); }

    /// The .vxt file this document is saved to; empty when it has none yet
    /// (a new scene, or the bundled sample, which is never written over).
    const QString& filePath() const { return mFilePath; }
    /// The name shown in the title bar.
    const QString& displayName() const { return mDisplayName; }
    /// After a successful Save As.
    void setFilePath(const QString& path);

    /// Replaces the whole scene (New, Open) and drops the source mesh;
    /// emits replaced() and sourceMeshChanged().
    void replace(Project project, const QString& filePath, const QString& displayName);

    /// Metadata keys of the absolute paths (UTF-8) of the mesh files the
    /// scene was voxelized from, in import order: kSourceMeshKey for the one
    /// it was made from (Replace), then sourceMeshKey(1) = "source.mesh.2",
    /// "source.mesh.3", ... for each mesh merged into it since.
    static constexpr const char* kSourceMeshKey = "source.mesh";
    static std::string sourceMeshKey(int index);
    /// Every source mesh path, in import order (stops at the first gap).
    QStringList sourceMeshPaths() const;
    /// The last of sourceMeshPaths(); empty when there is none.
    QString sourceMeshPath() const;
    /// The source meshes in memory, as one mesh (merged meshes appended in
    /// import order); null when there is none or it was not read yet (a
    /// reopened project: see sourceMeshPaths()).
    const std::shared_ptr<const TriangleMesh>& sourceMesh() const { return mSourceMesh; }
    /// Sets the source mesh in memory (display state, not an edit: the
    /// voxels and metadata do not change); emits sourceMeshChanged().
    void setSourceMesh(std::shared_ptr<const TriangleMesh> mesh);
    /// Exchanges the scene and source mesh with the given ones, keeping the
    /// file path: the one step of ImportCommand's redo and undo. Emits
    /// replaced() and sourceMeshChanged().
    void swapScene(Project& project, std::shared_ptr<const TriangleMesh>& mesh);

    /// Applies the changes in order and returns how many were applied: all
    /// of them unless one fails (a voxel outside the grid, or the octree's
    /// memory budget), which stops the batch there and emits editFailed.
    /// Emits voxelsChanged with the voxels that did change.
    std::size_t apply(std::span<const VoxelChange> changes);

    /// The ambient occlusion of the voxel faces (Project::ao: saved with the
    /// project, and read from it). Invariant: when set, it equals
    /// AmbientOcclusion::compute on tree() except right after an edit, until
    /// AoShading either updates it (an AmbientOcclusion::Update computed on
    /// a worker thread for a copy of the tree, then applyAoUpdate; or
    /// updateAo with the edited boxes, while shading is on, coalesced) or
    /// drops it (shading off). A loaded or
    /// swapped-in project keeps the AO it holds, which matches its tree.
    const std::optional<AmbientOcclusion>& ao() const { return mProject.ao; }
    /// Sets (or, with nullopt, drops) the AO; the caller computed it for tree().
    void setAo(std::optional<AmbientOcclusion> ao);
    /// AmbientOcclusion::update on tree() for edits confined to `edited`
    /// (no-op without AO). Same exceptions as AmbientOcclusion::update.
    void updateAo(std::span<const Box> edited);
    /// AmbientOcclusion::apply (no-op without AO): the AO then describes
    /// the tree the update was computed for. Same exceptions.
    void applyAoUpdate(AmbientOcclusion::Update update);

    /// The first solid voxel along a world ray (the core's exact ray cast,
    /// through the live octree, so an edit costs the next pick nothing),
    /// within the grid.
    std::optional<RayHit> pick(glm::dvec3 origin, glm::dvec3 direction) const;

signals:
    void replaced();
    void voxelsChanged(const std::vector<voxtree::Index3>& voxels);
    void editFailed(const QString& reason);
    void filePathChanged();
    void sourceMeshChanged();

private:
    Project mProject;
    QString mFilePath;
    QString mDisplayName;
    std::shared_ptr<const TriangleMesh> mSourceMesh;
    Octree::Cursor mCursor;
};

} // namespace voxtree::editor
