// BackgroundTask: the job runs off the GUI thread, reports progress, and
// ends in exactly one of done/failed on the GUI thread; Cancel wins even
// when it comes after the job's last check; without a dialog it runs and
// cancels the same.
#include <BackgroundTask.h>

#include <voxtree/Error.h>

#include <QApplication>
#include <QProgressDialog>
#include <QPushButton>
#include <QTest>
#include <QThread>
#include <QWidget>

#include <atomic>

using namespace voxtree;
using namespace voxtree::editor;

class TestBackgroundTask : public QObject {
    Q_OBJECT
private slots:
    void runsOffTheGuiThreadAndCallsDoneOnIt()
    {
        QWidget parent;
        std::atomic<Qt::HANDLE> workThread{nullptr};
        Qt::HANDLE doneThread = nullptr;
        int done = 0, failed = 0;
        BackgroundTask::start(
            &parent, QStringLiteral("job"),
            [&](const ProgressFn& progress) {
                workThread = QThread::currentThreadId();
                QVERIFY(progress(0.5));
            },
            [&] {
                doneThread = QThread::currentThreadId();
                ++done;
            },
            [&](const QString&, bool) { ++failed; });
        QTRY_COMPARE(done + failed, 1);
        QCOMPARE(done, 1);
        QVERIFY(workThread.load() != nullptr);
        QVERIFY(workThread.load() != QThread::currentThreadId());
        QCOMPARE(doneThread, QThread::currentThreadId());
    }

    void aFailureReportsTheReason()
    {
        QWidget parent;
        QString reason;
        bool cancelled = true;
        int done = 0;
        BackgroundTask::start(
            &parent, QStringLiteral("job"),
            [](const ProgressFn&) { throw Error(Error::Kind::Format, "bad file: no header"); }, [&] { ++done; },
            [&](const QString& r, bool c) {
                reason = r;
                cancelled = c;
            });
        QTRY_VERIFY(!reason.isEmpty());
        QCOMPARE(reason, QStringLiteral("bad file: no header"));
        QVERIFY(!cancelled);
        QCOMPARE(done, 0);
    }

    void cancelStopsTheJobAtItsNextCheck()
    {
        QWidget parent;
        std::atomic<bool> started{false};
        std::atomic<int> checks{0};
        int done = 0, cancelledCount = 0;
        BackgroundTask* task = BackgroundTask::start(
            &parent, QStringLiteral("job"),
            [&](const ProgressFn& progress) {
                started = true;
                for (;;) { // would never end without a cancel
                    ++checks;
                    if (!progress(0.25))
                        throw Error(Error::Kind::Cancelled, "cancelled");
                    QThread::yieldCurrentThread();
                }
            },
            [&] { ++done; }, [&](const QString& r, bool c) { cancelledCount += (c && r.isEmpty()) ? 1 : 0; });
        QTRY_VERIFY(started.load());
        QTRY_COMPARE(task->fraction(), 0.25);
        QVERIFY(task->isRunning());
        QVERIFY(task->dialog() != nullptr);
        QCOMPARE(task->dialog()->objectName(), QStringLiteral("progressDialog"));
        auto* cancelButton = task->dialog()->findChild<QPushButton*>();
        QVERIFY(cancelButton != nullptr);
        cancelButton->click(); // what the user's click does
        QTRY_COMPARE(cancelledCount, 1);
        QCOMPARE(done, 0);
    }

    void aCancelAfterTheJobFinishedStillCancels()
    {
        QWidget parent;
        std::atomic<bool> finished{false};
        int done = 0, cancelledCount = 0;
        BackgroundTask* task = BackgroundTask::start(
            &parent, QStringLiteral("job"), [&](const ProgressFn&) { finished = true; }, [&] { ++done; },
            [&](const QString&, bool c) { cancelledCount += c ? 1 : 0; });
        // Cancel from the GUI thread before its event loop has delivered
        // the worker's end: the result must be dropped.
        while (!finished.load())
            QThread::yieldCurrentThread();
        task->cancel();
        QTRY_COMPARE(done + cancelledCount, 1);
        QCOMPARE(cancelledCount, 1);
    }

    void withoutADialogItRunsAndCancelsTheSame()
    {
        QObject owner;
        std::atomic<Qt::HANDLE> workThread{nullptr};
        int done = 0, cancelledCount = 0;
        BackgroundTask* quick = BackgroundTask::startWithoutDialog(
            &owner,
            [&](const ProgressFn& progress) {
                workThread = QThread::currentThreadId();
                QVERIFY(progress(1.0));
            },
            [&] { ++done; }, [&](const QString&, bool) { ++cancelledCount; });
        QVERIFY(quick->dialog() == nullptr);
        QTRY_COMPARE(done + cancelledCount, 1);
        QCOMPARE(done, 1);
        QVERIFY(workThread.load() != QThread::currentThreadId());

        std::atomic<bool> started{false};
        BackgroundTask* endless = BackgroundTask::startWithoutDialog(
            &owner,
            [&](const ProgressFn& progress) {
                started = true;
                while (progress(0.5))
                    QThread::yieldCurrentThread();
                throw Error(Error::Kind::Cancelled, "cancelled");
            },
            [&] { ++done; }, [&](const QString& r, bool c) { cancelledCount += (c && r.isEmpty()) ? 1 : 0; });
        QTRY_VERIFY(started.load());
        QVERIFY(endless->dialog() == nullptr);
        endless->cancel();
        QTRY_COMPARE(cancelledCount, 1);
        QCOMPARE(done, 1);
    }

    void destroyingTheParentJoinsARunningWorker()
    {
        std::atomic<bool> started{false}, returned{false};
        int calls = 0;
        {
            QWidget parent;
            BackgroundTask::start(
                &parent, QStringLiteral("job"),
                [&](const ProgressFn& progress) {
                    started = true;
                    while (progress(0.0))
                        QThread::yieldCurrentThread();
                    returned = true;
                    throw Error(Error::Kind::Cancelled, "cancelled");
                },
                [&] { ++calls; }, [&](const QString&, bool) { ++calls; });
            QTRY_VERIFY(started.load());
        } // ~QWidget deletes the task, which cancels and joins the worker
        QVERIFY(returned.load());
        QCOMPARE(calls, 0);
    }
};

QTEST_MAIN(TestBackgroundTask)
#include "TestBackgroundTask.moc"
