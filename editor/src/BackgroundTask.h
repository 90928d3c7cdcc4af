#pragma once
// One long job of the core (voxelizing, ambient occlusion, loading, saving)
// run off the GUI thread, so the window keeps drawing and answering while
// it works. The job gets a voxtree::ProgressFn: the fractions it reports
// drive a progress dialog (objectName "progressDialog", window-modal, shown
// after kShowDelayMs so quick jobs do not flash one; startWithoutDialog has
// none), and its Cancel button
// (or cancel()) makes the ProgressFn return false, so the core stops at its
// next safe point with Error(Cancelled), leaving its inputs as they were.
//
// Threads: `work` runs on a worker thread and must touch only what it was
// given (copies, or data the GUI does not change while the task runs);
// `done` and `failed` run on the GUI thread after the worker has ended.
// Exactly one of them is called, once; a Cancel that comes after the job
// finished but before `done` ran still counts as a cancel (nothing changes). The task deletes itself after that
// (deleteLater), and ~BackgroundTask cancels and joins a running worker, so
// a window closed mid-job never leaves a thread behind.

#include <voxtree/Progress.h>

#include <QObject>
#include <QPointer>
#include <QProgressDialog>
#include <QString>
#include <QTimer>

#include <atomic>
#include <exception>
#include <functional>
#include <memory>

class QThread;
class QWidget;

namespace voxtree::editor {

class BackgroundTask : public QObject {
    Q_OBJECT
public:
    static constexpr int kShowDelayMs = 250;

    /// Runs on the worker thread; reports through the ProgressFn, throws on
    /// failure (voxtree::Error(Cancelled) when cancelled).
    using Work = std::function<void(const ProgressFn& progress)>;
    using Done = std::function<void()>;
    /// `cancelled` tells a user's Cancel from a failure; `reason` is the
    /// exception's what() (empty when cancelled).
    using Failed = std::function<void(const QString& reason, bool cancelled)>;

    /// Starts `work` now. `label` is the dialog's text ("Voxelizing
    /// bunny.obj..."); the dialog is window-modal to `parent`.
    static BackgroundTask* start(QWidget* parent, const QString& label, Work work, Done done, Failed failed);
    /// The same without a dialog, for short jobs the window must not wait
    /// for (an AO update while painting): cancel() is then the only way to
    /// stop it, and the caller says what is going on.
    static BackgroundTask* startWithoutDialog(QObject* parent, Work work, Done done, Failed failed);

    ~BackgroundTask() override;

    bool isRunning() const;
    /// Asks the job to stop (it ends with `failed(…, true)`).
    void cancel();
    /// Last fraction the job reported, in [0, 1].
    double fraction() const { return mFraction.load(std::memory_order_relaxed); }
    /// The dialog (null once the task has ended).
    QProgressDialog* dialog() const { return mDialog; }

signals:
    /// After done or failed ran.
    void ended(bool succeeded);

private:
    /// `dialogParent` null: no dialog.
    BackgroundTask(QObject* parent, QWidget* dialogParent, const QString& label, Work work, Done done, Failed failed);
    void poll();
    void finish();

    Work mWork;
    Done mDone;
    Failed mFailed;
    QPointer<QProgressDialog> mDialog;
    QThread* mThread = nullptr;
    QTimer mPollTimer;
    std::atomic<double> mFraction{0.0};
    std::atomic<bool> mCancel{false};
    std::exception_ptr mError; ///< written by the worker, read after it ended
    bool mEnded = false;
};

} // namespace voxtree::editor
