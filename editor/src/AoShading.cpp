#include "AoShading.h"

#include "BackgroundTask.h"
#include "Document.h"
#include "VoxelScene.h"

#include <voxtree/Error.h>

#include <QAction>
#include <QElapsedTimer>
#include <QWidget>

#include <algorithm>
#include <memory>

namespace voxtree::editor {

namespace {
constexpr int kUpdatePollMs = 250;
} // namespace

AoShading::AoShading(Document& document, VoxelScene& scene, QWidget* window)
    : QObject(window), mDocument(document), mScene(scene), mWindow(window),
      mAction(new QAction(tr("&AO Shading"), window))
{
    mAction->setObjectName(QStringLiteral("actionAoShading"));
    mAction->setCheckable(true);
    mAction->setStatusTip(tr("Shade the voxel faces by their ambient occlusion"));
    connect(mAction, &QAction::toggled, this, &AoShading::toggled);
    mFlushTimer.setSingleShot(true);
    mFlushTimer.setInterval(0);
    connect(&mFlushTimer, &QTimer::timeout, this, &AoShading::startUpdate);
    mUpdatePoll.setInterval(kUpdatePollMs);
    connect(&mUpdatePoll, &QTimer::timeout, this, [this] {
        if (mUpdate)
            emit message(tr("Updating ambient occlusion... %1%").arg(int(mUpdate->fraction() * 100.0)));
    });
}

AoShading::~AoShading()
{
    ++mJob; // a task ending in its destructor changes nothing
    delete mTask.data();
    delete mUpdate.data();
}

const AmbientOcclusion* AoShading::shown() const
{
    return mAction->isChecked() && mDocument.ao() ? &*mDocument.ao() : nullptr;
}

BackgroundTask* AoShading::task() const
{
    return mTask.data();
}

BackgroundTask* AoShading::updateTask() const
{
    return mUpdate.data();
}

bool AoShading::upToDate() const
{
    return shown() && !mTask && !mUpdate && mPending.empty();
}

void AoShading::toggled(bool on)
{
    if (!on) {
        turnOff({});
        return;
    }
    if (mDocument.ao()) { // kept up to date (or read from the project): shown as it is
        mScene.rebuildAll(mDocument.grid(), shown());
        emit shadingChanged();
        return;
    }
    startCompute();
}

void AoShading::startCompute()
{
    ++mJob;
    if (mTask)
        mTask->cancel(); // its result belongs to an older job: dropped
    dropUpdate();
    mPending.clear();
    mFlushTimer.stop();
    const int job = mJob;
    // The worker reads a copy: the tree may change (an edit, a new
    // document) while it runs.
    auto tree = std::make_shared<const Octree>(mDocument.tree());
    auto ao = std::make_shared<AmbientOcclusion>();
    mTask = BackgroundTask::start(
        mWindow, tr("Computing ambient occlusion..."),
        [tree, ao](const ProgressFn& progress) { ao->compute(*tree, progress); },
        [this, job, ao] {
            if (job != mJob)
                return;
            mTask = nullptr;
            mDocument.setAo(std::move(*ao));
            mScene.rebuildAll(mDocument.grid(), shown());
            emit shadingChanged();
            startUpdate(); // edits made while it ran
        },
        [this, job](const QString& reason, bool cancelled) {
            if (job != mJob)
                return;
            mTask = nullptr;
            turnOff(cancelled ? tr("Ambient occlusion cancelled.") : tr("Ambient occlusion failed: %1").arg(reason));
        });
}

void AoShading::turnOff(const QString& why)
{
    ++mJob;
    if (mTask)
        mTask->cancel(); // it ends on its own; its result is dropped
    mTask = nullptr;
    dropUpdate();
    // The AO stays in the project (it is saved) while it matches the tree:
    // it does unless edits are waiting for their update.
    if (!mPending.empty())
        mDocument.setAo(std::nullopt);
    mPending.clear();
    mFlushTimer.stop();
    if (mAction->isChecked()) {
        const QSignalBlocker block(mAction);
        mAction->setChecked(false);
    }
    if (mScene.shaded())
        mScene.rebuildAll(mDocument.grid());
    if (!why.isEmpty())
        emit message(why);
    emit shadingChanged();
}

void AoShading::voxelsChanged(const std::vector<Index3>& voxels)
{
    if (voxels.empty())
        return;
    if (!mAction->isChecked()) {
        mDocument.setAo(std::nullopt); // stale now, and not shown: dropped, not saved
        return;
    }
    Box box{voxels.front(), voxels.front()};
    for (const Index3& v : voxels) {
        box.min = {std::min(box.min.x, v.x), std::min(box.min.y, v.y), std::min(box.min.z, v.z)};
        box.max = {std::max(box.max.x, v.x), std::max(box.max.y, v.y), std::max(box.max.z, v.z)};
    }
    mPending.push_back(box);
    if (!mTask && !mUpdate)
        mFlushTimer.start(); // else the running job starts the update when it ends
}

void AoShading::dropUpdate()
{
    if (mUpdate)
        mUpdate->cancel(); // it ends on its own; its result is dropped (the caller bumped mJob)
    mUpdate = nullptr;
    mInFlight = 0;
    mUpdatePoll.stop();
}

void AoShading::startUpdate()
{
    if (mTask || mUpdate || !mDocument.ao() || mPending.empty())
        return;
    const int job = mJob;
    // The worker reads copies: the tree changes with every edit of the
    // stroke while it runs, and the Document's AO stays shown.
    auto tree = std::make_shared<const Octree>(mDocument.tree());
    auto boxes = std::make_shared<const std::vector<Box>>(mPending);
    auto result = std::make_shared<AmbientOcclusion::Update>();
    const AoSettings settings = mDocument.ao()->settings();
    const int levels = mDocument.ao()->levels();
    mInFlight = mPending.size();
    mUpdateClock.start();
    mUpdatePoll.start();
    emit message(tr("Updating ambient occlusion..."));
    mUpdate = BackgroundTask::startWithoutDialog(
        this,
        [tree, boxes, result, settings, levels](const ProgressFn& progress) {
            *result = AmbientOcclusion::recompute(settings, levels, *tree, *boxes, progress);
        },
        [this, job, boxes, result] {
            if (job != mJob)
                return;
            mUpdate = nullptr;
            mUpdatePoll.stop();
            if (!mDocument.ao())
                return; // dropped meanwhile (every way to drop it also bumps mJob)
            try {
                mDocument.applyAoUpdate(std::move(*result));
            } catch (const std::exception& e) {
                turnOff(tr("Ambient occlusion dropped: %1").arg(QString::fromUtf8(e.what())));
                return;
            }
            mPending.erase(mPending.begin(), mPending.begin() + std::ptrdiff_t(mInFlight));
            mInFlight = 0;
            mScene.updateNear(mDocument.grid(), *boxes, mDocument.ao()->influenceRadius(), shown());
            emit message(tr("Ambient occlusion updated in %1 ms").arg(mUpdateClock.elapsed()));
            emit shadingChanged();
            startUpdate(); // the edits made while it ran
        },
        [this, job](const QString& reason, bool cancelled) {
            if (job != mJob)
                return;
            dropUpdate();
            turnOff(cancelled ? tr("Ambient occlusion update cancelled.")
                              : tr("Ambient occlusion dropped: %1").arg(reason));
        });
}

void AoShading::flush()
{
    if (mTask || !mDocument.ao() || mPending.empty())
        return;
    if (mUpdate) {
        ++mJob; // its result is dropped: everything pending is applied here
        dropUpdate();
    }
    mFlushTimer.stop();
    QElapsedTimer clock;
    clock.start();
    try {
        mDocument.updateAo(mPending);
    } catch (const std::exception& e) {
        turnOff(tr("Ambient occlusion dropped: %1").arg(QString::fromUtf8(e.what())));
        return;
    }
    mScene.updateNear(mDocument.grid(), mPending, mDocument.ao()->influenceRadius(), shown());
    mPending.clear();
    emit message(tr("Ambient occlusion updated in %1 ms").arg(clock.elapsed()));
    emit shadingChanged();
}

void AoShading::documentReplaced()
{
    ++mJob;
    if (mTask)
        mTask->cancel(); // computed for the scene replaced
    mTask = nullptr;
    dropUpdate();
    mPending.clear();
    mFlushTimer.stop();
    if (mAction->isChecked() && !mDocument.ao())
        startCompute(); // a project that holds AO (read or swapped in) is shown as it is
}

} // namespace voxtree::editor
