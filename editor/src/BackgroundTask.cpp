#include "BackgroundTask.h"

#include <voxtree/Error.h>

#include <QProgressDialog>
#include <QThread>
#include <QWidget>

#include <algorithm>
#include <cmath>

namespace voxtree::editor {

namespace {
constexpr int kSteps = 1000; // dialog range
constexpr int kPollMs = 30;
} // namespace

BackgroundTask* BackgroundTask::start(QWidget* parent, const QString& label, Work work, Done done, Failed failed)
{
    return new BackgroundTask(parent, parent, label, std::move(work), std::move(done), std::move(failed));
}

BackgroundTask* BackgroundTask::startWithoutDialog(QObject* parent, Work work, Done done, Failed failed)
{
    return new BackgroundTask(parent, nullptr, {}, std::move(work), std::move(done), std::move(failed));
}

BackgroundTask::BackgroundTask(QObject* parent, QWidget* dialogParent, const QString& label, Work work, Done done,
                               Failed failed)
    : QObject(parent), mWork(std::move(work)), mDone(std::move(done)), mFailed(std::move(failed))
{
    if (dialogParent) {
        mDialog = new QProgressDialog(label, tr("Cancel"), 0, kSteps, dialogParent);
        mDialog->setObjectName(QStringLiteral("progressDialog"));
        mDialog->setWindowModality(Qt::WindowModal);
        mDialog->setMinimumDuration(kShowDelayMs);
        mDialog->setAutoClose(false);
        mDialog->setAutoReset(false);
        mDialog->setValue(0);
        connect(mDialog, &QProgressDialog::canceled, this, &BackgroundTask::cancel);
    }

    mThread = QThread::create([this] {
        const ProgressFn progress = [this](double f) {
            if (std::isfinite(f))
                mFraction.store(std::clamp(f, 0.0, 1.0), std::memory_order_relaxed);
            return !mCancel.load(std::memory_order_relaxed);
        };
        try {
            if (mCancel.load())
                throw Error(Error::Kind::Cancelled, "cancelled");
            mWork(progress);
        } catch (...) {
            mError = std::current_exception();
        }
    });
    // Queued to this object's (the GUI) thread: finish() runs there.
    connect(mThread, &QThread::finished, this, &BackgroundTask::finish, Qt::QueuedConnection);
    connect(&mPollTimer, &QTimer::timeout, this, &BackgroundTask::poll);
    mPollTimer.start(kPollMs);
    mThread->start();
}

BackgroundTask::~BackgroundTask()
{
    if (mThread) {
        mCancel.store(true);
        mThread->wait();
        delete mThread;
    }
    delete mDialog;
}

bool BackgroundTask::isRunning() const
{
    return !mEnded;
}

void BackgroundTask::cancel()
{
    mCancel.store(true);
    if (mDialog)
        mDialog->setLabelText(tr("Cancelling..."));
}

void BackgroundTask::poll()
{
    if (mDialog && !mDialog->wasCanceled())
        mDialog->setValue(int(std::lround(fraction() * (kSteps - 1)))); // kSteps would end the dialog
}

void BackgroundTask::finish()
{
    if (mEnded)
        return;
    mEnded = true;
    mPollTimer.stop();
    mThread->wait();
    delete mThread;
    mThread = nullptr;
    if (mDialog) {
        mDialog->hide();
        mDialog->deleteLater();
    }

    // A Cancel that came after the job's last check still wins: the user
    // asked for nothing to change, so the result is dropped.
    if (!mError && mCancel.load())
        mError = std::make_exception_ptr(Error(Error::Kind::Cancelled, "cancelled"));
    const bool succeeded = !mError;
    if (succeeded) {
        if (mDone)
            mDone();
    } else {
        bool cancelled = false;
        QString reason;
        try {
            std::rethrow_exception(mError);
        } catch (const Error& e) {
            cancelled = e.kind() == Error::Kind::Cancelled;
            reason = QString::fromUtf8(e.what());
        } catch (const std::bad_alloc&) {
            reason = tr("not enough memory for this job");
        } catch (const std::exception& e) {
            reason = QString::fromUtf8(e.what());
        } catch (...) {
            reason = tr("unknown error");
        }
        if (cancelled)
            reason.clear();
        if (mFailed)
            mFailed(reason, cancelled);
    }
    emit ended(succeeded);
    deleteLater();
}

} // namespace voxtree::editor
