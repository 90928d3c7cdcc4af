#include "VoxelizeDialog.h"

#include <voxtree/Error.h>

#include <QApplication>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QMetaObject>
#include <QPointer>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QThreadPool>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace voxtree::editor {

namespace {

constexpr int kDefaultResolution = 128;
constexpr int kMaxResolution = 1 << kMaxLevels;
constexpr double kMinSpinVoxelSize = 1e-6; // the spin box shows 6 decimals

QString formatBytes(double bytes)
{
    return QLocale().formattedDataSize(qint64(std::min(bytes, 9.0e18)), 1, QLocale::DataSizeTraditionalFormat);
}

} // namespace

VoxelizeDialog::VoxelizeDialog(std::shared_ptr<const TriangleMesh> mesh, const QString& meshName,
                               const VoxelGrid& scene, QWidget* parent)
    : QDialog(parent), mMesh(std::move(mesh)), mSceneVoxelSize(scene.frame().voxelSize()),
      mBudget(Octree::defaultMemoryBudget()), mVoxelSize(new QDoubleSpinBox(this)), mResolution(new QSpinBox(this)),
      mMode(new QComboBox(this)), mReplace(new QRadioButton(tr("&Replace the scene"), this)),
      mMerge(new QRadioButton(tr("&Merge into the scene"), this)), mEstimate(new QLabel(this)),
      mWarning(new QLabel(this)), mButtons(new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this))
{
    setObjectName(QStringLiteral("voxelizeDialog"));
    setWindowTitle(tr("Voxelize %1").arg(meshName));
    mBounds = mMesh ? mMesh->bounds() : TriangleMesh::Bounds{};
    const glm::dvec3 size = mBounds.size();
    mLongestSide = std::max({size.x, size.y, size.z});
    const std::int64_t n = scene.tree().size();
    mSceneMin = scene.frame().voxelMin({0, 0, 0});
    mSceneMax = scene.frame().voxelMin({n, n, n});
    mSceneBytes = scene.tree().bytes();
    mSceneVoxels = n;

    mVoxelSize->setObjectName(QStringLiteral("voxelSizeSpin"));
    mVoxelSize->setDecimals(6);
    mVoxelSize->setRange(kMinSpinVoxelSize, GridFrame::kMaxVoxelSize);
    mVoxelSize->setSuffix(QStringLiteral(" m"));
    mVoxelSize->setSingleStep(0.01);
    mVoxelSize->setToolTip(tr("Edge length of one voxel, in metres"));
    mResolution->setObjectName(QStringLiteral("resolutionSpin"));
    mResolution->setRange(1, kMaxResolution);
    mResolution->setToolTip(tr("Voxels across the longest side of the mesh"));
    mMode->setObjectName(QStringLiteral("modeCombo"));
    mMode->addItem(tr("Conservative: every voxel a triangle touches"), int(Voxelizer::Mode::Conservative));
    mMode->addItem(tr("Thin: a 6-separating surface, one voxel thick"), int(Voxelizer::Mode::Thin));
    mMode->addItem(tr("Solid: voxels whose centre is inside the mesh"), int(Voxelizer::Mode::Solid));
    mReplace->setObjectName(QStringLiteral("replaceRadio"));
    mMerge->setObjectName(QStringLiteral("mergeRadio"));
    mMerge->setToolTip(tr("Add the voxels to the current scene, in its voxel size and grid"));
    mReplace->setChecked(true);
    mEstimate->setObjectName(QStringLiteral("estimateLabel"));
    mWarning->setObjectName(QStringLiteral("estimateWarning"));
    mWarning->setWordWrap(true);
    mWarning->setStyleSheet(QStringLiteral("color: #b03000"));
    mButtons->setObjectName(QStringLiteral("buttonBox"));

    auto* form = new QFormLayout;
    form->addRow(tr("Mesh:"), new QLabel(tr("%1 · %L2 triangles · %3 x %4 x %5 m")
                                             .arg(meshName)
                                             .arg(qulonglong(mMesh ? mMesh->triangles().size() : 0))
                                             .arg(size.x, 0, 'g', 4)
                                             .arg(size.y, 0, 'g', 4)
                                             .arg(size.z, 0, 'g', 4),
                                         this));
    form->addRow(tr("&Voxel size:"), mVoxelSize);
    form->addRow(tr("&Resolution:"), mResolution);
    form->addRow(tr("M&ode:"), mMode);
    auto* target = new QVBoxLayout;
    target->addWidget(mReplace);
    target->addWidget(mMerge);
    form->addRow(tr("Target:"), target);
    form->addRow(tr("Estimate:"), mEstimate);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(mWarning);
    layout->addWidget(mButtons);

    // A closed mesh is usually wanted filled; an open one can only be a shell.
    const bool closed = mMesh && mMesh->topology().watertight();
    mMode->setCurrentIndex(closed ? 2 : 0);
    {
        const QSignalBlocker block(mResolution);
        mResolution->setValue(kDefaultResolution);
    }
    resolutionEdited();

    connect(mResolution, &QSpinBox::valueChanged, this, &VoxelizeDialog::resolutionEdited);
    connect(mVoxelSize, &QDoubleSpinBox::valueChanged, this, &VoxelizeDialog::voxelSizeEdited);
    connect(mMode, &QComboBox::currentIndexChanged, this, &VoxelizeDialog::updateEstimate);
    connect(mMerge, &QRadioButton::toggled, this, &VoxelizeDialog::targetChanged);
    connect(mButtons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(mButtons, &QDialogButtonBox::rejected, this, &QDialog::reject);
}

Voxelizer::Options VoxelizeDialog::options() const
{
    Voxelizer::Options o;
    o.mode = Voxelizer::Mode(mMode->currentData().toInt());
    if (merge()) {
        o.voxelSize = mSceneVoxelSize;
    } else if (mUseResolution) {
        o.resolution = mResolution->value();
    } else {
        o.voxelSize = mVoxelSize->value();
    }
    o.maxBytes = mBudget;
    return o;
}

bool VoxelizeDialog::merge() const
{
    return mMerge->isChecked();
}

void VoxelizeDialog::setBudget(std::uint64_t bytes)
{
    mBudget = bytes;
    updateEstimate();
}

void VoxelizeDialog::resolutionEdited()
{
    mUseResolution = true;
    if (mLongestSide > 0.0) {
        const QSignalBlocker block(mVoxelSize);
        mVoxelSize->setValue(std::max(kMinSpinVoxelSize, mLongestSide / mResolution->value()));
    }
    updateEstimate();
}

void VoxelizeDialog::voxelSizeEdited()
{
    mUseResolution = false;
    if (mLongestSide > 0.0) {
        const QSignalBlocker block(mResolution);
        const double r = std::round(mLongestSide / mVoxelSize->value());
        mResolution->setValue(int(std::clamp(r, 1.0, double(kMaxResolution))));
    }
    updateEstimate();
}

void VoxelizeDialog::targetChanged()
{
    // Merging voxelizes in the scene's frame: its voxel size is the only one.
    const bool m = merge();
    mVoxelSize->setEnabled(!m);
    mResolution->setEnabled(!m);
    if (m) {
        const QSignalBlocker a(mVoxelSize), b(mResolution);
        mVoxelSize->setValue(mSceneVoxelSize);
        if (mLongestSide > 0.0)
            mResolution->setValue(
                int(std::clamp(std::round(mLongestSide / mSceneVoxelSize), 1.0, double(kMaxResolution))));
    } else if (mUseResolution) {
        resolutionEdited();
        return;
    } else {
        voxelSizeEdited();
        return;
    }
    updateEstimate();
}

VoxelizeDialog::Outcome VoxelizeDialog::computeEstimate(const TriangleMesh* mesh, const Voxelizer::Options& options)
{
    Outcome out;
    if (!mesh || mesh->empty()) {
        out.error = tr("The mesh has no triangles to voxelize.");
        return out;
    }
    try {
        out.estimate = Voxelizer::estimate(*mesh, options);
        out.ok = true;
    } catch (const Error& e) {
        out.outOfRange = e.kind() == Error::Kind::OutOfRange;
        out.error = QString::fromUtf8(e.what());
    } catch (const std::exception& e) {
        out.error = tr("The estimate failed: %1").arg(QString::fromUtf8(e.what()));
    }
    return out;
}

void VoxelizeDialog::updateEstimate()
{
    const Voxelizer::Options o = options();
    const std::uint64_t generation = ++mEstimateGeneration;
    if (!mMesh || mMesh->triangles().size() < kAsyncEstimateTriangles) {
        mEstimating = false;
        showEstimate(computeEstimate(mMesh.get(), o));
        return;
    }
    mEstimating = true;
    mAcceptable = false;
    mEstimate->setText(tr("estimating..."));
    mWarning->clear();
    mWarning->setVisible(false);
    mButtons->button(QDialogButtonBox::Ok)->setEnabled(false);
    // The worker shares the (immutable) mesh; the answer goes back through
    // the application object, which outlives the dialog, and is used only
    // when the dialog still exists and its settings have not changed since.
    QThreadPool::globalInstance()->start([self = QPointer<VoxelizeDialog>(this), mesh = mMesh, o, generation] {
        Outcome out = computeEstimate(mesh.get(), o);
        QMetaObject::invokeMethod(
            qApp,
            [self, generation, out = std::move(out)] {
                if (self && self->mEstimateGeneration == generation) {
                    self->mEstimating = false;
                    self->showEstimate(out);
                }
            },
            Qt::QueuedConnection);
    });
}

void VoxelizeDialog::showEstimate(const Outcome& outcome)
{
    QString warning;
    mEstimate->clear();
    if (outcome.ok) {
        const Voxelizer::Estimate& e = outcome.estimate;
        // A merge works on a copy of the scene, which the undo step keeps.
        const double bytes = double(e.bytes) + (merge() ? double(mSceneBytes) : 0.0);
        const std::int64_t n = std::int64_t(1) << e.levels;
        mEstimate->setText(tr("about %L1 voxels, %2 peak memory; grid of %L3 voxels per side, %4 m each")
                               .arg(qulonglong(e.voxels))
                               .arg(formatBytes(bytes))
                               .arg(qlonglong(merge() ? mSceneVoxels : n))
                               .arg(merge() ? mSceneVoxelSize : e.frame.voxelSize(), 0, 'g', 6));
        if (mBudget > 0 && bytes > double(mBudget)) {
            warning = tr("This needs about %1, more than the octree's memory budget of %2: choose a larger "
                         "voxel size or a lower resolution.")
                          .arg(formatBytes(bytes), formatBytes(double(mBudget)));
        } else if (merge()) {
            const TriangleMesh::Bounds& b = mBounds;
            const bool misses = b.max.x < mSceneMin.x || b.max.y < mSceneMin.y || b.max.z < mSceneMin.z ||
                                b.min.x > mSceneMax.x || b.min.y > mSceneMax.y || b.min.z > mSceneMax.z;
            const bool clipped = b.min.x < mSceneMin.x || b.min.y < mSceneMin.y || b.min.z < mSceneMin.z ||
                                 b.max.x > mSceneMax.x || b.max.y > mSceneMax.y || b.max.z > mSceneMax.z;
            if (misses) {
                warning = tr("The mesh lies entirely outside the scene's grid: nothing would be merged.");
            } else if (clipped) {
                // Not a reason to refuse: say it, keep OK.
                mEstimate->setText(mEstimate->text() +
                                   tr("\nParts of the mesh outside the scene's grid will be clipped."));
            }
        }
    } else if (merge() && outcome.outOfRange) { // the mesh alone would not fit; clipping does
        mEstimate->setText(tr("the mesh is larger than an octree at the scene's voxel size; only the part "
                              "inside the scene's grid will be merged"));
    } else {
        warning = outcome.error;
    }
    mAcceptable = warning.isEmpty();
    mWarning->setText(warning);
    mWarning->setVisible(!mAcceptable);
    mButtons->button(QDialogButtonBox::Ok)->setEnabled(mAcceptable);
}

} // namespace voxtree::editor
