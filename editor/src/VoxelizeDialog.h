#pragma once
// Import Mesh's settings, asked before any voxel is made: the voxel size in
// metres or the resolution (voxels across the mesh's longest side; the two
// are linked, the one edited last is what Voxelizer::Options gets), the
// mode (conservative, thin, solid), and whether the voxels replace the scene
// or merge into it (merging uses the scene's voxel size and grid, so those
// inputs are locked to it). The estimated voxel count and peak memory
// (Voxelizer::estimate) follow every change; OK is disabled, with the
// reason shown, when the estimate fails (the mesh spans more than the
// grid's 2^21 voxels, or lies beyond its reach), exceeds the octree's
// memory budget, or (merge) the mesh misses the scene's grid entirely.
// The estimate reads every triangle (a tenth of a second per million), so
// for meshes of kAsyncEstimateTriangles and more it runs on a worker
// thread: the dialog keeps answering, says "estimating...", and OK stays
// disabled until the estimate for the current settings has arrived (older
// ones are dropped).
//
// objectNames, for tests: "voxelizeDialog", "voxelSizeSpin",
// "resolutionSpin", "modeCombo", "replaceRadio", "mergeRadio",
// "estimateLabel", "estimateWarning", "buttonBox".

#include <voxtree/Voxelizer.h>

#include <QDialog>

#include <cstdint>
#include <memory>

class QComboBox;
class QDialogButtonBox;
class QDoubleSpinBox;
class QLabel;
class QRadioButton;
class QSpinBox;

namespace voxtree::editor {

class VoxelizeDialog : public QDialog {
    Q_OBJECT
public:
    /// `scene` is the grid a merge would go into; `sceneBytes` its octree's
    /// size (a merge holds a copy of it while working).
    VoxelizeDialog(std::shared_ptr<const TriangleMesh> mesh, const QString& meshName, const VoxelGrid& scene,
                   QWidget* parent = nullptr);

    /// What the voxelizer gets (maxBytes is the octree's memory budget).
    Voxelizer::Options options() const;
    bool merge() const;
    /// True when the current settings can run (OK is enabled).
    bool acceptable() const { return mAcceptable; }
    /// The memory budget the estimate is checked against (Octree's default).
    std::uint64_t budget() const { return mBudget; }
    /// For tests and callers with their own limit.
    void setBudget(std::uint64_t bytes);
    /// True while an estimate for the current settings runs off the GUI thread.
    bool estimating() const { return mEstimating; }

    static constexpr std::size_t kAsyncEstimateTriangles = 100000;

private:
    /// Voxelizer::estimate's answer, or why it has none.
    struct Outcome {
        bool ok = false;
        Voxelizer::Estimate estimate;
        bool outOfRange = false; ///< Error(OutOfRange): the mesh alone does not fit a grid
        QString error;
    };
    static Outcome computeEstimate(const TriangleMesh* mesh, const Voxelizer::Options& options);
    void showEstimate(const Outcome& outcome);

    void resolutionEdited();
    void voxelSizeEdited();
    void targetChanged();
    void updateEstimate();

    std::shared_ptr<const TriangleMesh> mMesh;
    TriangleMesh::Bounds mBounds; ///< the mesh's, computed once
    double mLongestSide = 0.0;
    double mSceneVoxelSize = 1.0;
    glm::dvec3 mSceneMin{0.0}, mSceneMax{0.0};
    std::uint64_t mSceneBytes = 0;
    std::int64_t mSceneVoxels = 0; ///< per axis
    std::uint64_t mBudget = 0;
    bool mUseResolution = true; ///< the resolution was edited last
    bool mAcceptable = false;
    bool mEstimating = false;
    std::uint64_t mEstimateGeneration = 0; ///< bumped by every change of the settings

    QDoubleSpinBox* mVoxelSize;
    QSpinBox* mResolution;
    QComboBox* mMode;
    QRadioButton* mReplace;
    QRadioButton* mMerge;
    QLabel* mEstimate;
    QLabel* mWarning;
    QDialogButtonBox* mButtons;
};

} // namespace voxtree::editor
