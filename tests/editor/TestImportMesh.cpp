// File > Import Mesh through the real window: the file dialog, reading off
// the GUI thread, the VoxelizeDialog, voxelizing off the GUI thread, and one
// undo step. The scene must equal what the core's Voxelizer makes for the
// same settings; Undo restores the previous scene exactly; merging gives the
// union; bad files and Cancel change nothing; the source mesh can be shown.
#include "EditorTestSupport.h"

#include <BackgroundTask.h>
#include <SourceMeshLayer.h>
#include <ToolController.h>
#include <VoxelScene.h>
#include <VoxelizeDialog.h>

#include <voxtree/MeshImporter.h>
#include <voxtree/Voxelizer.h>

#include <QAction>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QLabel>
#include <QMessageBox>
#include <QPointer>
#include <QProgressDialog>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStatusBar>
#include <QTemporaryDir>

#include <cmath>

using namespace voxtree;
using namespace voxtree::editor;

Q_DECLARE_METATYPE(voxtree::Voxelizer::Mode)

namespace {

QString bunnyPath()
{
    return QStringLiteral(VOXTREE_SOURCE_DIR "/resources/meshes/bunny.obj");
}

QString testMesh(const char* name)
{
    return QStringLiteral(VOXTREE_SOURCE_DIR "/tests/data/meshes/") + QLatin1String(name);
}

TriangleMesh readMesh(const QString& path)
{
    return MeshImporter::read(std::filesystem::path(path.toStdString()));
}

/// What the dialog is set to before OK.
struct Settings {
    Voxelizer::Mode mode = Voxelizer::Mode::Conservative;
    int resolution = 0;     ///< used when > 0
    double voxelSize = 0.0; ///< used when > 0 (and resolution is 0)
    bool merge = false;
};

void setUp(VoxelizeDialog* d, const Settings& s)
{
    if (s.merge)
        d->findChild<QRadioButton*>(QStringLiteral("mergeRadio"))->setChecked(true);
    else
        d->findChild<QRadioButton*>(QStringLiteral("replaceRadio"))->setChecked(true);
    auto* mode = d->findChild<QComboBox*>(QStringLiteral("modeCombo"));
    mode->setCurrentIndex(mode->findData(int(s.mode)));
    if (s.resolution > 0)
        d->findChild<QSpinBox*>(QStringLiteral("resolutionSpin"))->setValue(s.resolution);
    else if (s.voxelSize > 0.0)
        d->findChild<QDoubleSpinBox*>(QStringLiteral("voxelSizeSpin"))->setValue(s.voxelSize);
}

QPushButton* okButton(VoxelizeDialog* d)
{
    return d->findChild<QDialogButtonBox*>(QStringLiteral("buttonBox"))->button(QDialogButtonBox::Ok);
}

void trigger(MainWindow& window, const char* action)
{
    auto* a = window.findChild<QAction*>(QLatin1String(action));
    QVERIFY2(a, action);
    a->trigger();
}

} // namespace

class TestImportMesh : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void importMatchesTheCoreAndUndoes_data();
    void importMatchesTheCoreAndUndoes();
    void voxelSizeAndResolutionAreLinked();
    void mergeGivesTheUnion();
    void badMeshShowsErrorAndChangesNothing_data();
    void badMeshShowsErrorAndChangesNothing();
    void cancelDuringVoxelizingChangesNothing();
    void importWarningsGoToTheStatusBar();
    void windowPaintsWhileVoxelizing();
    void editsAreRefusedWhileAJobRuns();
    void overBudgetOrTooLargeDisablesOk();
    void showSourceMeshChangesTheFrame();
    void meshOnTheCommandLineIsImported();
    void reopenedProjectOffersTheSourceMesh();
    void mergedMeshesAllStaySources();

private:
    /// Import Mesh through the menu, the file dialog and the voxelize
    /// dialog (set to `s`, then OK). True when both dialogs were answered.
    static bool importThroughMenu(MainWindow& window, const QString& path, const Settings& s);

    QTemporaryDir mDir;
};

bool TestImportMesh::importThroughMenu(MainWindow& window, const QString& path, const Settings& s)
{
    test::WhenModal<QFileDialog> file(QStringLiteral("importDialog"), [&](QFileDialog* dialog) {
        dialog->selectFile(path);
        static_cast<QDialog*>(dialog)->accept();
    });
    bool okEnabled = false;
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, s);
        okEnabled = okButton(dialog)->isEnabled();
        okButton(dialog)->click();
    });
    trigger(window, "actionImportMesh");
    return file.done() && voxelize.done() && okEnabled;
}

void TestImportMesh::importMatchesTheCoreAndUndoes_data()
{
    QTest::addColumn<Voxelizer::Mode>("mode");
    QTest::newRow("conservative") << Voxelizer::Mode::Conservative;
    QTest::newRow("thin") << Voxelizer::Mode::Thin;
    QTest::newRow("solid") << Voxelizer::Mode::Solid;
}

void TestImportMesh::importMatchesTheCoreAndUndoes()
{
    QFETCH(Voxelizer::Mode, mode);
    MainWindow window;
    window.start({}); // the sample scene
    QVERIFY(test::showAndWaitForFrame(window));
    const Project before = window.document().project();
    QVERIFY(!before.grid.tree().empty());
    const int commands = window.undoStack().count();

    QVERIFY(importThroughMenu(window, bunnyPath(), {mode, 40, 0.0, false}));

    Voxelizer::Options o;
    o.mode = mode;
    o.resolution = 40;
    const Voxelizer::Result expected = Voxelizer::voxelize(readMesh(bunnyPath()), o);
    QVERIFY(expected.grid.tree().solidVoxelCount() > 0);
    QCOMPARE(window.document().tree().solidVoxelCount(), expected.grid.tree().solidVoxelCount());
    QVERIFY(window.document().grid() == expected.grid); // same frame, levels and voxels
    QCOMPARE(window.undoStack().count(), commands + 1);
    QVERIFY(window.isWindowModified());
    QVERIFY(window.scene().chunkCount() > 0);
    QVERIFY(window.document().sourceMesh());
    QCOMPARE(window.document().sourceMeshPath(), QFileInfo(bunnyPath()).absoluteFilePath());
    QVERIFY(test::waitForStatistics(window));
    auto* count = window.findChild<QLabel*>(QStringLiteral("countLabel"));
    QVERIFY2(count->text().contains(QLocale().toString(qulonglong(expected.grid.tree().solidVoxelCount()))),
             qPrintable(count->text()));

    trigger(window, "actionUndo");
    QVERIFY(window.document().project() == before);
    QVERIFY(!window.document().sourceMesh());
    QVERIFY(!window.isWindowModified());
    trigger(window, "actionRedo");
    QVERIFY(window.document().grid() == expected.grid);
    QVERIFY(window.document().sourceMesh());
    window.undoStack().setClean();
}

void TestImportMesh::voxelSizeAndResolutionAreLinked()
{
    MainWindow window;
    const TriangleMesh bunny = readMesh(bunnyPath());
    const glm::dvec3 size = bunny.bounds().size();
    const double longest = std::max({size.x, size.y, size.z});
    int shownResolution = 0;
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Conservative, 0, 0.25, false});
        shownResolution = dialog->findChild<QSpinBox*>(QStringLiteral("resolutionSpin"))->value();
        okButton(dialog)->click();
    });
    QVERIFY(window.importFile(bunnyPath()));
    QVERIFY(voxelize.done());
    QCOMPARE(shownResolution, int(std::round(longest / 0.25)));
    Voxelizer::Options o;
    o.voxelSize = 0.25;
    QVERIFY(window.document().grid() == Voxelizer::voxelize(bunny, o).grid);
    QCOMPARE(window.document().grid().frame().voxelSize(), 0.25);
    window.undoStack().setClean();
}

void TestImportMesh::mergeGivesTheUnion()
{
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    const Project before = window.document().project();
    const QString cube = testMesh("cube.obj"); // [0, 1]^3 m: inside the sample's grid

    bool locked = false;
    double shownSize = 0.0;
    test::WhenModal<QFileDialog> file(QStringLiteral("importDialog"), [&](QFileDialog* dialog) {
        dialog->selectFile(cube);
        static_cast<QDialog*>(dialog)->accept();
    });
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Solid, 0, 0.0, true});
        auto* spin = dialog->findChild<QDoubleSpinBox*>(QStringLiteral("voxelSizeSpin"));
        locked = !spin->isEnabled();
        shownSize = spin->value();
        okButton(dialog)->click();
    });
    trigger(window, "actionImportMesh");
    QVERIFY(file.done() && voxelize.done());
    QVERIFY(locked); // merging uses the scene's voxel size
    QCOMPARE(shownSize, before.grid.frame().voxelSize());

    // The union of the scene and the mesh's voxels in the scene's frame.
    VoxelGrid meshOnly(before.grid.levels(), before.grid.frame());
    Voxelizer::Options o;
    o.mode = Voxelizer::Mode::Solid;
    Voxelizer::voxelizeInto(meshOnly, readMesh(cube), o);
    QVERIFY(meshOnly.tree().solidVoxelCount() > 0);
    Octree expected = before.grid.tree();
    expected.merge(meshOnly.tree());
    QVERIFY(expected.solidVoxelCount() > before.grid.tree().solidVoxelCount());
    QVERIFY(window.document().tree() == expected);
    QVERIFY(window.document().grid().frame() == before.grid.frame());

    trigger(window, "actionUndo");
    QVERIFY(window.document().project() == before);
    trigger(window, "actionRedo");
    QVERIFY(window.document().tree() == expected);
    window.undoStack().setClean();
}

void TestImportMesh::badMeshShowsErrorAndChangesNothing_data()
{
    QTest::addColumn<QString>("name");
    QTest::newRow("garbage") << QStringLiteral("bad_garbage.obj");
    QTest::newRow("empty") << QStringLiteral("bad_empty.obj");
    QTest::newRow("points only") << QStringLiteral("bad_points.obj");
    QTest::newRow("nan") << QStringLiteral("bad_nan.obj");
    QTest::newRow("absurd header") << QStringLiteral("bad_absurd.ply");
}

void TestImportMesh::badMeshShowsErrorAndChangesNothing()
{
    QFETCH(QString, name);
    const QString path = testMesh(name.toLatin1().constData());
    QVERIFY(QFile::exists(path));
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    const Project before = window.document().project();
    const int commands = window.undoStack().count();
    const QString title = window.windowTitle();

    QSignalSpy errors(&window, &MainWindow::errorReported);
    test::WhenModal<QFileDialog> file(QStringLiteral("importDialog"), [&](QFileDialog* dialog) {
        dialog->selectFile(path);
        static_cast<QDialog*>(dialog)->accept();
    });
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"),
                                             [](VoxelizeDialog* dialog) { dialog->reject(); });
    trigger(window, "actionImportMesh");
    QVERIFY(file.done());
    QVERIFY(!voxelize.done()); // never got that far
    QCOMPARE(errors.count(), 1);
    QVERIFY2(errors.front().at(1).toString().contains(name), qPrintable(errors.front().at(1).toString()));
    QMessageBox* box = nullptr;
    QVERIFY(QTest::qWaitFor([&] {
        box = window.findChild<QMessageBox*>(QStringLiteral("errorBox"));
        return box && box->isVisible();
    }));
    QVERIFY2(box->text().contains(name), qPrintable(box->text()));
    box->button(QMessageBox::Ok)->click();

    QVERIFY(window.document().project() == before);
    QCOMPARE(window.undoStack().count(), commands);
    QCOMPARE(window.windowTitle(), title);
    QVERIFY(!window.isWindowModified());
}

void TestImportMesh::cancelDuringVoxelizingChangesNothing()
{
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    const Project before = window.document().project();
    const int commands = window.undoStack().count(), index = window.undoStack().index();

    QStringList labels;
    connect(&window, &MainWindow::taskStarted, this, [&](BackgroundTask* task) {
        labels << task->dialog()->labelText();
        if (labels.size() == 2) // the voxelizing job: Cancel right away (a Cancel always wins)
            task->dialog()->findChild<QPushButton*>()->click();
    });
    QVERIFY(importThroughMenu(window, bunnyPath(), {Voxelizer::Mode::Solid, 200, 0.0, false}));
    QCOMPARE(labels.size(), 2);
    QVERIFY2(labels[0].startsWith(QStringLiteral("Reading")), qPrintable(labels[0]));
    QVERIFY2(labels[1].startsWith(QStringLiteral("Voxelizing")), qPrintable(labels[1]));

    QVERIFY(window.document().project() == before);
    QCOMPARE(window.undoStack().count(), commands);
    QCOMPARE(window.undoStack().index(), index);
    QVERIFY(!window.isWindowModified());
    QVERIFY(!window.document().sourceMesh());
    QVERIFY2(window.statusBar()->currentMessage().contains(QStringLiteral("cancelled")),
             qPrintable(window.statusBar()->currentMessage()));
}

void TestImportMesh::importWarningsGoToTheStatusBar()
{
    const QString path = testMesh("degenerate.obj");
    ImportReport report;
    MeshImporter::read(std::filesystem::path(path.toStdString()), &report);
    QVERIFY(report.degenerateTriangles > 0);
    MainWindow window;
    QSignalSpy errors(&window, &MainWindow::errorReported);
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Conservative, 8, 0.0, false});
        okButton(dialog)->click();
    });
    QVERIFY(window.importFile(path));
    QCOMPARE(errors.count(), 0); // a warning, not an error
    const QString message = window.statusBar()->currentMessage();
    QVERIFY2(message.contains(QLocale().toString(qulonglong(report.degenerateTriangles)) +
                              QStringLiteral(" degenerate triangles skipped")),
             qPrintable(message));
    window.undoStack().setClean();
}

void TestImportMesh::windowPaintsWhileVoxelizing()
{
    MainWindow window;
    QVERIFY(test::showAndWaitForFrame(window));
    bool paintedWhileRunning = false;
    connect(&window, &MainWindow::taskStarted, this, [&](BackgroundTask* task) {
        if (!task->dialog()->labelText().startsWith(QStringLiteral("Voxelizing")))
            return;
        QPointer<BackgroundTask> running(task);
        const std::uint64_t frames = window.view().framesRendered();
        window.view().update();
        // Frames keep coming from the GUI thread while the worker works.
        (void)QTest::qWaitFor([&] { return window.view().framesRendered() > frames || !running; }, 20000);
        paintedWhileRunning = running && running->isRunning() && window.view().framesRendered() > frames;
        if (running)
            running->cancel();
    });
    // Big enough to take seconds (millions of surface voxels).
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Conservative, 2048, 0.0, false});
        okButton(dialog)->click();
    });
    QVERIFY(!window.importFile(bunnyPath()));
    QVERIFY(voxelize.done());
    QVERIFY(paintedWhileRunning);
    QVERIFY(window.document().tree().empty());
}

void TestImportMesh::editsAreRefusedWhileAJobRuns()
{
    // The sample scene with one edit to undo; during a long voxelize job a
    // click on the scene and Undo change nothing, and both work again after.
    MainWindow window;
    window.start({});
    QVERIFY(test::showAndWaitForFrame(window));
    window.undoStack().push(new QUndoCommand(QStringLiteral("marker")));
    auto* undo = window.findChild<QAction*>(QStringLiteral("actionUndo"));
    QVERIFY(undo && undo->isEnabled());
    const Octree before = window.document().tree();
    bool checked = false, undoDisabled = false, toolsDisabled = false, unchanged = false;
    connect(&window, &MainWindow::taskStarted, this, [&](BackgroundTask* task) {
        if (!task->dialog()->labelText().startsWith(QStringLiteral("Voxelizing")))
            return;
        undoDisabled = !undo->isEnabled();
        toolsDisabled = !window.toolController().isEnabled();
        undo->trigger(); // a disabled action does nothing
        QTest::mouseClick(&window.view(), Qt::LeftButton, {}, window.view().rect().center());
        unchanged = window.document().tree() == before && window.undoStack().index() == 1;
        checked = true;
        task->cancel();
    });
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Conservative, 2048, 0.0, false});
        okButton(dialog)->click();
    });
    QVERIFY(!window.importFile(bunnyPath()));
    QVERIFY(checked);
    QVERIFY(undoDisabled);
    QVERIFY(toolsDisabled);
    QVERIFY(unchanged);
    QVERIFY(undo->isEnabled());
    QVERIFY(window.toolController().isEnabled());
    // The same click now paints: the check above was not vacuous.
    QTest::mouseClick(&window.view(), Qt::LeftButton, {}, window.view().rect().center());
    QVERIFY(window.document().tree() != before);
    window.undoStack().setClean();
}

void TestImportMesh::overBudgetOrTooLargeDisablesOk()
{
    MainWindow window;
    window.start({});
    const Project before = window.document().project();
    bool tooLargeDisabled = false, fineEnabled = false, budgetDisabled = false;
    QString tooLargeWhy, budgetWhy;
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        auto* warning = dialog->findChild<QLabel*>(QStringLiteral("estimateWarning"));
        setUp(dialog, {Voxelizer::Mode::Conservative, 1 << kMaxLevels, 0.0, false}); // beyond a 2^21 grid
        tooLargeDisabled = !okButton(dialog)->isEnabled() && !dialog->acceptable();
        tooLargeWhy = warning->text();
        auto* estimate = dialog->findChild<QLabel*>(QStringLiteral("estimateLabel"));
        setUp(dialog, {Voxelizer::Mode::Conservative, 32, 0.0, false});
        const QString at32 = estimate->text();
        setUp(dialog, {Voxelizer::Mode::Conservative, 64, 0.0, false});
        fineEnabled = okButton(dialog)->isEnabled() && warning->isHidden() && !at32.isEmpty() &&
                      estimate->text() != at32; // follows the settings live
        dialog->setBudget(1024);                // far below what 64^3 needs
        budgetDisabled = !okButton(dialog)->isEnabled();
        budgetWhy = warning->text();
        dialog->findChild<QDialogButtonBox*>(QStringLiteral("buttonBox"))->button(QDialogButtonBox::Cancel)->click();
    });
    QVERIFY(!window.importFile(bunnyPath()));
    QVERIFY(voxelize.done());
    QVERIFY(tooLargeDisabled);
    QVERIFY(!tooLargeWhy.isEmpty());
    QVERIFY(fineEnabled);
    QVERIFY(budgetDisabled);
    QVERIFY2(budgetWhy.contains(QStringLiteral("budget")), qPrintable(budgetWhy));
    QVERIFY(window.document().project() == before);
    QCOMPARE(window.undoStack().count(), 0);
}

void TestImportMesh::showSourceMeshChangesTheFrame()
{
    MainWindow window; // the empty scene
    QVERIFY(test::showAndWaitForFrame(window));
    auto* show = window.findChild<QAction*>(QStringLiteral("actionShowSourceMesh"));
    QVERIFY(show && show->isCheckable());
    QVERIFY(!show->isEnabled()); // no source mesh yet

    QVERIFY(importThroughMenu(window, bunnyPath(), {Voxelizer::Mode::Solid, 32, 0.0, false}));
    QVERIFY(show->isEnabled());
    QVERIFY(!show->isChecked());
    const QImage off = window.view().grabFramebuffer();

    show->trigger();
    QVERIFY(show->isChecked());
    QVERIFY(window.sourceMeshLayer().isVisible());
    QCOMPARE(window.sourceMeshLayer().triangleCount(), window.document().sourceMesh()->triangles().size());
    const QImage on = window.view().grabFramebuffer();
    QVERIFY2(test::differingFraction(off, on) > 0.02, qPrintable(QString::number(test::differingFraction(off, on))));
    // Where the mesh is: at its centre the translucent mesh tints the voxels.
    const TriangleMesh::Bounds b = window.document().sourceMesh()->bounds();
    const std::optional<QPointF> centre = window.view().project(0.5 * (b.min + b.max));
    QVERIFY(centre);
    const QPoint px = (*centre * window.view().devicePixelRatioF()).toPoint();
    QVERIFY(on.rect().contains(px));
    QVERIFY(on.pixel(px) != off.pixel(px));

    show->trigger();
    const QImage offAgain = window.view().grabFramebuffer();
    QVERIFY(test::differingFraction(off, offAgain) < 0.001);

    // Undo takes the source mesh with the scene: the action is disabled again.
    trigger(window, "actionUndo");
    QVERIFY(!show->isEnabled());
    window.undoStack().setClean();
}

void TestImportMesh::meshOnTheCommandLineIsImported()
{
    MainWindow window;
    QVERIFY(MainWindow::isMeshFile(bunnyPath()));
    QVERIFY(!MainWindow::isMeshFile(QStringLiteral("scene.vxt")));
    test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
        setUp(dialog, {Voxelizer::Mode::Thin, 24, 0.0, false});
        okButton(dialog)->click();
    });
    window.start({bunnyPath()});
    QVERIFY(voxelize.done());
    Voxelizer::Options o;
    o.mode = Voxelizer::Mode::Thin;
    o.resolution = 24;
    QVERIFY(window.document().grid() == Voxelizer::voxelize(readMesh(bunnyPath()), o).grid);
    window.undoStack().setClean();
}

void TestImportMesh::reopenedProjectOffersTheSourceMesh()
{
    QVERIFY(mDir.isValid());
    const QString meshCopy = mDir.filePath(QStringLiteral("cube.obj"));
    QVERIFY(QFile::copy(testMesh("cube.obj"), meshCopy));
    const QString project = mDir.filePath(QStringLiteral("from-cube.vxt"));
    {
        MainWindow window;
        test::WhenModal<VoxelizeDialog> voxelize(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
            setUp(dialog, {Voxelizer::Mode::Solid, 16, 0.0, false});
            okButton(dialog)->click();
        });
        QVERIFY(window.importFile(meshCopy));
        QVERIFY(window.saveTo(project));
    }
    {
        MainWindow window;
        QVERIFY(window.openFile(project));
        QCOMPARE(window.document().sourceMeshPath(), meshCopy);
        QVERIFY(!window.document().sourceMesh()); // not read until shown
        auto* show = window.findChild<QAction*>(QStringLiteral("actionShowSourceMesh"));
        QVERIFY(show->isEnabled());
        show->trigger();
        QVERIFY(window.document().sourceMesh());
        QCOMPARE(window.document().sourceMesh()->triangles().size(), std::size_t(12));
        QVERIFY(window.sourceMeshLayer().isVisible());
        QVERIFY(!window.isWindowModified()); // showing it is not an edit
    }
    QVERIFY(QFile::remove(meshCopy));
    {
        MainWindow window;
        QVERIFY(window.openFile(project));
        QVERIFY(!window.findChild<QAction*>(QStringLiteral("actionShowSourceMesh"))->isEnabled());
    }
}

void TestImportMesh::mergedMeshesAllStaySources()
{
    QVERIFY(mDir.isValid());
    const QString cube = mDir.filePath(QStringLiteral("merge-cube.obj"));
    const QString prism = mDir.filePath(QStringLiteral("merge-prism.obj"));
    QVERIFY(QFile::copy(testMesh("cube.obj"), cube));
    QVERIFY(QFile::copy(testMesh("concave_prism.obj"), prism));
    const QString project = mDir.filePath(QStringLiteral("merged.vxt"));
    const std::size_t cubeTriangles = readMesh(cube).triangles().size();
    const std::size_t prismTriangles = readMesh(prism).triangles().size();
    {
        MainWindow window;
        test::WhenModal<VoxelizeDialog> first(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
            setUp(dialog, {Voxelizer::Mode::Solid, 8, 0.0, false});
            okButton(dialog)->click();
        });
        QVERIFY(window.importFile(cube));
        QVERIFY(first.done());
        test::WhenModal<VoxelizeDialog> second(QStringLiteral("voxelizeDialog"), [&](VoxelizeDialog* dialog) {
            setUp(dialog, {Voxelizer::Mode::Solid, 0, 0.0, true});
            okButton(dialog)->click();
        });
        QVERIFY(window.importFile(prism));
        QVERIFY(second.done());
        QCOMPARE(window.document().sourceMeshPaths(), (QStringList{cube, prism}));
        QVERIFY(window.document().sourceMesh());
        QCOMPARE(window.document().sourceMesh()->triangles().size(), cubeTriangles + prismTriangles);
        // Undo takes the merged mesh back off the list, redo puts it back.
        trigger(window, "actionUndo");
        QCOMPARE(window.document().sourceMeshPaths(), QStringList{cube});
        QCOMPARE(window.document().sourceMesh()->triangles().size(), cubeTriangles);
        trigger(window, "actionRedo");
        QCOMPARE(window.document().sourceMeshPaths(), (QStringList{cube, prism}));
        QVERIFY(window.saveTo(project));
    }
    {
        // Reopened: both are read when shown.
        MainWindow window;
        QVERIFY(window.openFile(project));
        QCOMPARE(window.document().sourceMeshPaths(), (QStringList{cube, prism}));
        QVERIFY(!window.document().sourceMesh());
        window.findChild<QAction*>(QStringLiteral("actionShowSourceMesh"))->trigger();
        QVERIFY(window.document().sourceMesh());
        QCOMPARE(window.document().sourceMesh()->triangles().size(), cubeTriangles + prismTriangles);
        QCOMPARE(window.sourceMeshLayer().triangleCount(), cubeTriangles + prismTriangles);
    }
    QVERIFY(QFile::remove(cube));
    {
        // One of them gone: the other is shown, and the status bar names the missing one.
        MainWindow window;
        QVERIFY(window.openFile(project));
        auto* show = window.findChild<QAction*>(QStringLiteral("actionShowSourceMesh"));
        QVERIFY(show->isEnabled());
        show->trigger();
        QVERIFY(window.document().sourceMesh());
        QCOMPARE(window.document().sourceMesh()->triangles().size(), prismTriangles);
        QVERIFY2(window.statusBar()->currentMessage().contains(QStringLiteral("merge-cube.obj")),
                 qPrintable(window.statusBar()->currentMessage()));
    }
}

QTEST_MAIN(TestImportMesh)
#include "TestImportMesh.moc"
