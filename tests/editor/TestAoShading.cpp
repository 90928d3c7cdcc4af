// View > AO Shading (editor/src/AoShading.h) through the real window: on,
// the sample's faces get darker where they are occluded and nowhere
// brighter, and off restores the frame exactly; the AO the scene draws is
// AmbientOcclusion::compute of the document's tree, face for face; after a
// paint click and after its undo the AO is again exactly compute's (the
// undo gives back the AO from before the click); the update after an edit
// runs on a worker while the window keeps control, edits made meanwhile are
// caught up, and a save in between saves the exact AO; Cancel leaves the toggle
// off and the scene plain; a new document gets its own AO.
#include "EditorTestSupport.h"

#include <AoShading.h>
#include <BackgroundTask.h>
#include <VoxelScene.h>

#include <voxtree/ProjectFile.h>

#include <QAction>
#include <QLabel>
#include <QPushButton>
#include <QStatusBar>
#include <QTemporaryDir>

#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

constexpr QSize kViewSize(480, 360);
constexpr int kAoTimeoutMs = 120000; // the whole sample on a loaded machine
// The sample's chimney is voxels (80..85, 50..70, 40..45); nothing is above it.
constexpr Index3 kChimneyTop{82, 70, 42};

AmbientOcclusion computed(const Octree& tree)
{
    AmbientOcclusion ao;
    ao.compute(tree);
    return ao;
}

int brightness(QRgb c)
{
    return qRed(c) + qGreen(c) + qBlue(c);
}

} // namespace

class TestAoShading : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void init();
    void cleanup();
    void shadingDarkensOccludedFacesAndOffRestores();
    void shownAoIsTheComputedAo();
    void paintAndUndoKeepTheAoExact();
    void updatesRunBesideTheWindowAndCatchUp();
    void saveDuringAnUpdateSavesTheExactAo();
    void cancelLeavesTheToggleOff();
    void newDocumentGetsItsOwnAo();
    void aoIsSavedAndReopenedWithTheProject();

private:
    QAction* toggle() const { return mWindow->findChild<QAction*>(QStringLiteral("actionAoShading")); }
    QImage frame() const { return mWindow->view().grabFramebuffer().convertToFormat(QImage::Format_RGB32); }
    bool turnOnAndWait()
    {
        toggle()->trigger();
        return toggle()->isChecked() && QTest::qWaitFor([&] { return mWindow->aoShading().upToDate(); }, kAoTimeoutMs);
    }
    void checkSceneShowsComputedAo();
    /// Event loop passes, one at a time, until the update after an edit has
    /// started. Its end reaches the GUI thread as a queued event, so it
    /// cannot also have ended within the same pass: right after this the
    /// update is running on its worker and the window has control.
    bool passUntilAnUpdateRuns()
    {
        for (int pass = 0; pass < 1000000 && !mWindow->aoShading().updateTask(); ++pass)
            QCoreApplication::processEvents();
        return mWindow->aoShading().updateTask() != nullptr;
    }

    std::unique_ptr<MainWindow> mWindow;
};

void TestAoShading::init()
{
    mWindow = std::make_unique<MainWindow>();
    QVERIFY(test::startSampleAt(*mWindow, kViewSize));
    mWindow->resetCamera();
    QVERIFY(toggle());
    QVERIFY(!toggle()->isChecked());
}

void TestAoShading::cleanup()
{
    mWindow->undoStack().setClean();
    mWindow.reset();
}

void TestAoShading::checkSceneShowsComputedAo()
{
    const AmbientOcclusion expected = computed(mWindow->document().tree());
    QVERIFY(mWindow->document().ao().has_value());
    QVERIFY(*mWindow->document().ao() == expected);
    const std::vector<AmbientOcclusion::Face> shown = mWindow->scene().shownShades();
    QCOMPARE(shown.size(), expected.faceCount());
    QVERIFY(std::equal(shown.begin(), shown.end(), expected.faces().begin()));
}

void TestAoShading::shadingDarkensOccludedFacesAndOffRestores()
{
    const QImage plain = frame();
    QVERIFY(turnOnAndWait());
    QVERIFY(mWindow->scene().shaded());
    const QImage shaded = frame();
    qint64 darker = 0, brighter = 0;
    for (int y = 0; y < plain.height(); ++y)
        for (int x = 0; x < plain.width(); ++x) {
            const int d = brightness(shaded.pixel(x, y)) - brightness(plain.pixel(x, y));
            darker += d < -24;
            brighter += d > 6;
        }
    const qint64 pixels = qint64(plain.width()) * plain.height();
    // The house's inner corners, the floor by its walls, under the eaves.
    QVERIFY2(darker > pixels / 100, qPrintable(QString::number(darker)));
    // AO only takes light away. (A few silhouette pixels may differ either
    // way: plain faces are drawn as merged rectangles, shaded ones as unit
    // quads, and the two tessellations cover edge pixels differently.)
    QVERIFY2(brighter <= pixels / 5000, qPrintable(QString::number(brighter)));
    // The status bar counts what is drawn: two triangles per face now.
    const auto* memory = mWindow->findChild<QLabel*>(QStringLiteral("memoryLabel"));
    QVERIFY(memory);
    const auto trianglesShown = [&] {
        return memory->text().contains(
            QStringLiteral(" as %L1 triangles ").arg(qulonglong(mWindow->scene().triangleCount())));
    };
    QCOMPARE(mWindow->scene().triangleCount(), 2 * mWindow->scene().faceCount());
    QVERIFY2(QTest::qWaitFor(trianglesShown, 5000), qPrintable(memory->text()));

    toggle()->trigger();
    QVERIFY(!toggle()->isChecked());
    QVERIFY(!mWindow->scene().shaded());
    QVERIFY(mWindow->scene().triangleCount() < mWindow->scene().faceCount()); // merged rectangles
    QVERIFY2(QTest::qWaitFor(trianglesShown, 5000), qPrintable(memory->text()));
    QVERIFY(mWindow->document().ao()); // kept: it still matches, and is saved with the project
    QCOMPARE(test::differingFraction(frame(), plain, 0), 0.0);
}

void TestAoShading::shownAoIsTheComputedAo()
{
    QVERIFY(turnOnAndWait());
    checkSceneShowsComputedAo();
}

void TestAoShading::paintAndUndoKeepTheAoExact()
{
    QVERIFY(turnOnAndWait());
    const AmbientOcclusion before = *mWindow->document().ao();

    // A paint click on the chimney's top face, from straight above.
    const QPoint p = test::lookDownOnTopFace(*mWindow, kChimneyTop);
    QVERIFY(mWindow->view().rect().contains(p));
    mWindow->findChild<QAction*>(QStringLiteral("toolPaint"))->trigger();
    QTest::mouseClick(&mWindow->view(), Qt::LeftButton, {}, p);
    QCOMPARE(mWindow->undoStack().count(), 1);
    QVERIFY(mWindow->document().tree().isSolid(kChimneyTop.x, kChimneyTop.y + 1, kChimneyTop.z));

    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    qInfo("AO update after a click: %s", qPrintable(mWindow->statusBar()->currentMessage()));
    QVERIFY(*mWindow->document().ao() != before);
    checkSceneShowsComputedAo();

    mWindow->undoStack().undo();
    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    QVERIFY(*mWindow->document().ao() == before);
    checkSceneShowsComputedAo();

    mWindow->undoStack().redo();
    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    checkSceneShowsComputedAo();
}

void TestAoShading::updatesRunBesideTheWindowAndCatchUp()
{
    QVERIFY(turnOnAndWait());
    Document& doc = mWindow->document();
    const std::vector<VoxelChange> first{{{3, 60, 3}, true}, {{4, 60, 3}, true}};
    QCOMPARE(doc.apply(first), first.size());
    QVERIFY(!mWindow->aoShading().upToDate());
    QVERIFY(passUntilAnUpdateRuns());
    QVERIFY(!mWindow->aoShading().task()); // no dialog, no modal job: the window keeps answering
    QVERIFY(mWindow->aoShading().shown()); // the AO from before the edit is still drawn
    QVERIFY(mWindow->statusBar()->currentMessage().startsWith(QStringLiteral("Updating ambient occlusion")));

    // Edits while it runs: they wait for it and get an update of their own.
    const std::vector<VoxelChange> second{{kChimneyTop + Index3{0, 1, 0}, true}, {{80, 50, 40}, false}};
    QCOMPARE(doc.apply(second), second.size());
    QVERIFY(mWindow->aoShading().updateTask());
    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    QVERIFY(*doc.ao() == computed(doc.tree()));
    QVERIFY(mWindow->statusBar()->currentMessage().startsWith(QStringLiteral("Ambient occlusion updated in")));
    checkSceneShowsComputedAo();

    // Turning shading off while an update runs cancels it: the AO, stale
    // now, is dropped rather than saved.
    const std::vector<VoxelChange> third{{{5, 60, 3}, true}};
    QCOMPARE(doc.apply(third), third.size());
    QVERIFY(passUntilAnUpdateRuns());
    QPointer<BackgroundTask> running = mWindow->aoShading().updateTask();
    toggle()->trigger();
    QVERIFY(!toggle()->isChecked());
    QVERIFY(!mWindow->aoShading().updateTask());
    QVERIFY(!doc.ao());
    QTRY_VERIFY(running.isNull()); // it ended (and deleted itself) without touching anything
    QVERIFY(!doc.ao());
    QVERIFY(!mWindow->scene().shaded());
}

void TestAoShading::saveDuringAnUpdateSavesTheExactAo()
{
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("edited.vxt"));
    QVERIFY(turnOnAndWait());
    const std::vector<VoxelChange> edit{{kChimneyTop + Index3{0, 1, 0}, true}};
    QCOMPARE(mWindow->document().apply(edit), edit.size());
    QVERIFY(passUntilAnUpdateRuns());
    QVERIFY(mWindow->saveTo(path)); // drops the running update and updates in place
    const Project saved = ProjectFile::load(path.toStdString());
    QVERIFY(saved.ao.has_value());
    QVERIFY(*saved.ao == computed(saved.grid.tree()));
    QVERIFY(saved.grid.tree().isSolid(kChimneyTop.x, kChimneyTop.y + 1, kChimneyTop.z));
    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    QVERIFY(*mWindow->document().ao() == *saved.ao);
    checkSceneShowsComputedAo();
}

void TestAoShading::cancelLeavesTheToggleOff()
{
    const QImage plain = frame();
    toggle()->trigger();
    BackgroundTask* task = mWindow->aoShading().task();
    QVERIFY(task && task->dialog());
    auto* cancel = task->dialog()->findChild<QPushButton*>();
    QVERIFY(cancel);
    cancel->click(); // what the user's click does
    QTRY_VERIFY(!toggle()->isChecked());
    QTRY_VERIFY(!mWindow->aoShading().task());
    QVERIFY(!mWindow->document().ao());
    QVERIFY(!mWindow->scene().shaded());
    QVERIFY(mWindow->statusBar()->currentMessage().contains(QStringLiteral("cancelled")));
    QCOMPARE(test::differingFraction(frame(), plain, 0), 0.0);
}

void TestAoShading::newDocumentGetsItsOwnAo()
{
    QVERIFY(turnOnAndWait());
    mWindow->findChild<QAction*>(QStringLiteral("actionNew"))->trigger();
    QVERIFY(toggle()->isChecked());
    const std::vector<VoxelChange> box{{{10, 0, 10}, true}, {{10, 1, 10}, true}, {{11, 0, 10}, true}};
    mWindow->document().apply(box); // while it computes, or after: either way exact
    QTRY_VERIFY_WITH_TIMEOUT(mWindow->aoShading().upToDate(), kAoTimeoutMs);
    QCOMPARE(mWindow->document().ao()->faceCount(), computed(mWindow->document().tree()).faceCount());
    checkSceneShowsComputedAo();
}

void TestAoShading::aoIsSavedAndReopenedWithTheProject()
{
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("with-ao.vxt"));
    QVERIFY(turnOnAndWait());
    const AmbientOcclusion ao = *mWindow->document().ao();
    QVERIFY(mWindow->saveTo(path));
    const Project saved = ProjectFile::load(path.toStdString());
    QVERIFY(saved.ao.has_value());
    QVERIFY(*saved.ao == ao);

    // Reopened with shading off: the AO comes with the file, and turning
    // shading on shows it at once, with no computation.
    toggle()->trigger();
    QVERIFY(!toggle()->isChecked());
    mWindow->findChild<QAction*>(QStringLiteral("actionNew"))->trigger();
    QVERIFY(!mWindow->document().ao());
    QVERIFY(mWindow->openFile(path));
    QVERIFY(mWindow->document().ao().has_value());
    QVERIFY(*mWindow->document().ao() == ao);
    toggle()->trigger();
    QVERIFY(toggle()->isChecked());
    QVERIFY(!mWindow->aoShading().task());
    QVERIFY(mWindow->aoShading().upToDate());
    checkSceneShowsComputedAo();

    // Shading off, then an edit: the AO no longer matches and is dropped,
    // so the next save has none (rather than a stale one).
    toggle()->trigger();
    const std::vector<VoxelChange> edit{{{3, 60, 3}, true}};
    QCOMPARE(mWindow->document().apply(edit), std::size_t(1));
    QVERIFY(!mWindow->document().ao());
    QVERIFY(mWindow->saveTo(path));
    QVERIFY(!ProjectFile::load(path.toStdString()).ao);
}

QTEST_MAIN(TestAoShading)
#include "TestAoShading.moc"
