// Saving and opening through the File menu and its dialogs: save, close,
// reopen gives the identical scene; a corrupted file shows an error naming
// the file and leaves the open document as it was; a failed save says why;
// unsaved changes are asked about before they are discarded.
#include "EditorTestSupport.h"

#include <BackgroundTask.h>
#include <SampleScene.h>
#include <VoxelScene.h>

#include <voxtree/ProjectFile.h>

#include <QAction>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>

#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

class TestSaveOpen : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void saveCloseReopenIsIdentical();
    void openThroughTheDialog();
    void corruptedFileShowsErrorAndChangesNothing();
    void corruptedFileOnTheCommandLine();
    void failedSaveSaysWhyAndKeepsTheDocument();
    void cancelledSaveKeepsThePreviousFile();
    void cancelledOpenKeepsTheDocument();
    void unsavedChangesAreAskedAbout();

private:
    static void trigger(MainWindow& window, const char* action)
    {
        auto* a = window.findChild<QAction*>(QLatin1String(action));
        QVERIFY2(a, action);
        a->trigger();
    }
    /// An edit through the undo stack, as a tool makes it.
    static void paintOneVoxel(MainWindow& window, Index3 v);
    QString writeCorruptedCopy(const QString& name);

    QTemporaryDir mDir;
};

void TestSaveOpen::paintOneVoxel(MainWindow& window, Index3 v)
{
    // Paint on the floor of the grid: the tool path without depending on
    // the camera (TestPaintErase covers clicks).
    auto* paint = window.findChild<QAction*>(QStringLiteral("toolPaint"));
    QVERIFY(paint);
    paint->trigger();
    // The floor under v is the top face of the (outside) voxel below it.
    const QPoint p = test::lookDownOnTopFace(window, v - Index3{0, 1, 0});
    QVERIFY(p != QPoint(-1, -1));
    QTest::mouseClick(&window.view(), Qt::LeftButton, {}, p);
    QVERIFY(window.document().tree().isSolid(v.x, v.y, v.z));
}

QString TestSaveOpen::writeCorruptedCopy(const QString& name)
{
    QFile sample(sampleScenePath());
    if (!sample.open(QIODevice::ReadOnly))
        return {};
    QByteArray bytes = sample.readAll();
    bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x5A); // breaks a section's CRC
    const QString path = mDir.filePath(name);
    QFile out(path);
    if (!out.open(QIODevice::WriteOnly) || out.write(bytes) != bytes.size())
        return {};
    return path;
}

void TestSaveOpen::saveCloseReopenIsIdentical()
{
    QVERIFY(mDir.isValid());
    const QString path = mDir.filePath(QStringLiteral("house.vxt"));
    Project saved;
    {
        MainWindow window;
        window.start({});
        QVERIFY(test::showAndWaitForFrame(window));
        paintOneVoxel(window, {10, 0, 2}); // the floor outside the slab
        QVERIFY(window.isWindowModified());

        // File > Save on the sample (a template) asks for a file name.
        test::WhenModal<QFileDialog> answer(QStringLiteral("saveDialog"), [&](QFileDialog* dialog) {
            dialog->selectFile(path);
            static_cast<QDialog*>(dialog)->accept(); // the Save/Open button
        });
        trigger(window, "actionSave");
        QVERIFY(answer.done());
        QVERIFY(QFile::exists(path));
        QVERIFY(!window.isWindowModified());
        QCOMPARE(window.document().filePath(), path);
        QCOMPARE(window.windowTitle(), QStringLiteral("house.vxt[*] - Voxtree Editor"));
        saved = window.document().project();
        QVERIFY(window.close()); // clean: closes without asking
    }
    MainWindow reopened;
    reopened.start({path});
    QVERIFY(reopened.document().project() == saved);
    QVERIFY(reopened.document().tree().isSolid(10, 0, 2));
    QCOMPARE(reopened.document().filePath(), path);
    QVERIFY(!reopened.isWindowModified());
}

void TestSaveOpen::openThroughTheDialog()
{
    const QString path = mDir.filePath(QStringLiteral("copy.vxt"));
    MainWindow first;
    first.start({});
    QVERIFY(first.saveTo(path));
    const Project expected = first.document().project();

    MainWindow window; // starts with the empty scene
    QVERIFY(window.document().tree().empty());
    test::WhenModal<QFileDialog> answer(QStringLiteral("openDialog"), [&](QFileDialog* dialog) {
        dialog->selectFile(path);
        static_cast<QDialog*>(dialog)->accept(); // the Save/Open button
    });
    trigger(window, "actionOpen");
    QVERIFY(answer.done());
    QVERIFY(window.document().project() == expected);
    QCOMPARE(window.document().displayName(), QStringLiteral("copy.vxt"));
}

void TestSaveOpen::corruptedFileShowsErrorAndChangesNothing()
{
    const QString bad = writeCorruptedCopy(QStringLiteral("corrupted.vxt"));
    QVERIFY(!bad.isEmpty());
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    const Project before = window.document().project();
    const QString title = window.windowTitle();
    const std::size_t chunks = window.scene().chunkCount();

    QSignalSpy errors(&window, &MainWindow::errorReported);
    QVERIFY(!window.openFile(bad));
    QCOMPARE(errors.count(), 1);
    const QString message = errors.front().at(1).toString();
    QVERIFY2(message.contains(bad), qPrintable(message));
    // The user sees it in a message box naming the file.
    QMessageBox* box = nullptr;
    QVERIFY(QTest::qWaitFor([&] {
        box = window.findChild<QMessageBox*>(QStringLiteral("errorBox"));
        return box && box->isVisible();
    }));
    QVERIFY2(box->text().contains(QStringLiteral("corrupted.vxt")), qPrintable(box->text()));
    box->button(QMessageBox::Ok)->click();
    QVERIFY(QTest::qWaitFor([&] { return !window.findChild<QMessageBox*>(QStringLiteral("errorBox")); }));

    QVERIFY(window.document().project() == before);
    QCOMPARE(window.windowTitle(), title);
    QCOMPARE(window.scene().chunkCount(), chunks);
    QVERIFY(!window.isWindowModified());
}

void TestSaveOpen::corruptedFileOnTheCommandLine()
{
    const QString bad = writeCorruptedCopy(QStringLiteral("bad-start.vxt"));
    MainWindow window;
    QSignalSpy errors(&window, &MainWindow::errorReported);
    window.start({bad});
    QCOMPARE(errors.count(), 1);
    QVERIFY(window.document().tree().empty()); // the empty scene, ready to work in
    QCOMPARE(window.document().displayName(), QStringLiteral("untitled.vxt"));
}

void TestSaveOpen::failedSaveSaysWhyAndKeepsTheDocument()
{
    const QString good = mDir.filePath(QStringLiteral("kept.vxt"));
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    QVERIFY(window.saveTo(good));
    QFile file(good);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const QByteArray original = file.readAll();
    file.close();
    paintOneVoxel(window, {10, 0, 2});
    QVERIFY(window.isWindowModified());

    // A path whose "directory" is a regular file cannot be written.
    const QString impossible = good + QStringLiteral("/inside.vxt");
    QSignalSpy errors(&window, &MainWindow::errorReported);
    QVERIFY(!window.saveTo(impossible));
    QCOMPARE(errors.count(), 1);
    QVERIFY2(errors.front().at(1).toString().contains(impossible), qPrintable(errors.front().at(1).toString()));
    QVERIFY(window.isWindowModified());
    QCOMPARE(window.document().filePath(), good);
    QVERIFY(file.open(QIODevice::ReadOnly));
    QCOMPARE(file.readAll(), original);
    window.undoStack().setClean();
}

void TestSaveOpen::cancelledSaveKeepsThePreviousFile()
{
    const QString path = mDir.filePath(QStringLiteral("cancelled.vxt"));
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    QVERIFY(window.saveTo(path));
    QFile file(path);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const QByteArray original = file.readAll();
    file.close();
    paintOneVoxel(window, {10, 0, 2});

    // Saving runs off the GUI thread; its Cancel always wins.
    int tasks = 0;
    auto c = connect(&window, &MainWindow::taskStarted, [&](BackgroundTask* task) {
        ++tasks;
        QVERIFY(task->dialog()->labelText().startsWith(QStringLiteral("Saving")));
        task->dialog()->findChild<QPushButton*>()->click();
    });
    QSignalSpy errors(&window, &MainWindow::errorReported);
    QVERIFY(!window.saveTo(path));
    disconnect(c);
    QCOMPARE(tasks, 1);
    QCOMPARE(errors.count(), 0); // the user asked for it: a status message, not an error
    QVERIFY2(window.statusBar()->currentMessage().contains(QStringLiteral("cancelled")),
             qPrintable(window.statusBar()->currentMessage()));
    QVERIFY(window.isWindowModified());
    QVERIFY(file.open(QIODevice::ReadOnly));
    QCOMPARE(file.readAll(), original);                                                                // byte for byte
    QVERIFY(QDir(mDir.path()).entryList(QDir::Files).filter(QStringLiteral("cancelled")).size() == 1); // no temp left
    window.undoStack().setClean();
}

void TestSaveOpen::cancelledOpenKeepsTheDocument()
{
    const QString path = mDir.filePath(QStringLiteral("to-open.vxt"));
    {
        MainWindow first;
        first.start({});
        QVERIFY(first.saveTo(path));
    }
    MainWindow window; // the empty scene
    const Project before = window.document().project();
    auto c = connect(&window, &MainWindow::taskStarted,
                     [&](BackgroundTask* task) { task->dialog()->findChild<QPushButton*>()->click(); });
    QVERIFY(!window.openFile(path));
    disconnect(c);
    QVERIFY(window.document().project() == before);
    QCOMPARE(window.document().displayName(), QStringLiteral("untitled.vxt"));
    QVERIFY(window.openFile(path)); // and without a Cancel it opens
    QVERIFY(!window.document().tree().empty());
}

void TestSaveOpen::unsavedChangesAreAskedAbout()
{
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    paintOneVoxel(window, {10, 0, 2});
    const Project edited = window.document().project();

    // Cancel: nothing happens.
    {
        test::WhenModal<QMessageBox> answer(QStringLiteral("saveChangesBox"),
                                            [](QMessageBox* box) { box->button(QMessageBox::Cancel)->click(); });
        trigger(window, "actionNew");
        QVERIFY(answer.done());
    }
    QVERIFY(window.document().project() == edited);
    QVERIFY(window.isWindowModified());
    // Closing asks too, and Cancel keeps the window open.
    {
        test::WhenModal<QMessageBox> answer(QStringLiteral("saveChangesBox"),
                                            [](QMessageBox* box) { box->button(QMessageBox::Cancel)->click(); });
        QVERIFY(!window.close());
        QVERIFY(answer.done());
    }
    // Discard: the new, empty scene.
    {
        test::WhenModal<QMessageBox> answer(QStringLiteral("saveChangesBox"),
                                            [](QMessageBox* box) { box->button(QMessageBox::Discard)->click(); });
        trigger(window, "actionNew");
        QVERIFY(answer.done());
    }
    QVERIFY(window.document().tree().empty());
    QVERIFY(!window.isWindowModified());
    QCOMPARE(window.windowTitle(), QStringLiteral("untitled.vxt[*] - Voxtree Editor"));
}

QTEST_MAIN(TestSaveOpen)
#include "TestSaveOpen.moc"
