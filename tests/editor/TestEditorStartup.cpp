// Starting the editor with no argument (MainWindow::start({}), what main()
// does): the bundled sample is loaded, drawn (the frame is not blank), and
// the status bar, the Octree panel and the title describe it.
#include "EditorTestSupport.h"
#include "FaceCount.h"

#include <OctreePanel.h>
#include <SampleScene.h>
#include <ToolController.h>
#include <VoxelScene.h>

#include <voxtree/ProjectFile.h>

#include <QLabel>
#include <QTableWidget>

using namespace voxtree;
using namespace voxtree::editor;

class TestEditorStartup : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void noArgumentOpensTheSample();
    void sampleIsDrawn();
    void statusBarAndOctreePanelDescribeTheScene();
    void titleShowsNameAndUnsavedMark();
};

void TestEditorStartup::noArgumentOpensTheSample()
{
    const QString sample = sampleScenePath();
    QVERIFY2(!sample.isEmpty(), "resources/scenes/sample.vxt not found");
    const Project expected = ProjectFile::load(sample.toStdString());

    MainWindow window;
    window.start({});
    QCOMPARE(window.document().displayName(), QStringLiteral("sample.vxt"));
    QVERIFY(window.document().filePath().isEmpty()); // a template: Save asks where
    QVERIFY(window.document().project() == expected);
    QVERIFY(!window.undoStack().canUndo());
    // Exposed faces only, all of them.
    QCOMPARE(window.scene().faceCount(), test::bruteForceExposedFaces(expected.grid.tree()));
    QVERIFY(window.scene().chunkCount() > 1);
}

void TestEditorStartup::sampleIsDrawn()
{
    MainWindow window;
    QVERIFY(test::showAndWaitForFrame(window));
    const QImage empty = window.view().grabFramebuffer(); // the new, empty scene
    window.start({});
    const QImage sample = window.view().grabFramebuffer();
    QVERIFY(!sample.isNull());
    QCOMPARE(sample.size(), empty.size());
    // Not blank: not one colour, not black, and the voxels cover a good part
    // of what the empty scene showed.
    QVERIFY2(test::distinctColours(sample) > 8, "the frame is (nearly) one colour");
    QVERIFY2(qGray(sample.pixel(sample.width() / 2, sample.height() / 2)) > 40, "the centre of the frame is black");
    const double covered = test::differingFraction(sample, empty);
    QVERIFY2(covered > 0.10, qPrintable(QStringLiteral("voxels cover only %1 of the frame").arg(covered)));
}

void TestEditorStartup::statusBarAndOctreePanelDescribeTheScene()
{
    MainWindow window;
    window.start({});
    QVERIFY(test::waitForStatistics(window));
    const Octree& tree = window.document().tree();

    auto* count = window.findChild<QLabel*>(QStringLiteral("countLabel"));
    QVERIFY(count);
    QVERIFY2(count->text().contains(QLocale().toString(qulonglong(tree.solidVoxelCount()))), qPrintable(count->text()));
    auto* memory = window.findChild<QLabel*>(QStringLiteral("memoryLabel"));
    QVERIFY(memory && memory->text().startsWith(QStringLiteral("octree ")));

    QTableWidget* table = window.octreePanel().table();
    QCOMPARE(table->rowCount(), tree.levels() + 2); // every level and the total
    const std::vector<std::uint64_t> nodes = tree.nodesPerLevel();
    const QLocale locale;
    std::uint64_t bytes = 0;
    for (int row = 0; row <= tree.levels(); ++row) {
        const int level = tree.levels() - row;
        QCOMPARE(table->item(row, OctreePanel::LevelColumn)->text(), QString::number(level));
        QCOMPARE(table->item(row, OctreePanel::NodesColumn)->text(),
                 locale.toString(qulonglong(nodes[std::size_t(level)])));
        QCOMPARE(table->item(row, OctreePanel::SizeVoxelsColumn)->text(),
                 QString::number(nodeSize(level)) + QStringLiteral("³"));
        bytes += locale.toULongLong(table->item(row, OctreePanel::BytesColumn)->text());
    }
    // The per-level bytes add up to the octree's own figure.
    QCOMPARE(bytes, std::uint64_t(tree.bytes()));
    QCOMPARE(table->item(tree.levels() + 1, OctreePanel::BytesColumn)->text(),
             locale.toString(qulonglong(tree.bytes())));
    // The sample has 5 cm voxels: a level-7 node is 6.4 m.
    QCOMPARE(table->item(0, OctreePanel::SizeMetresColumn)->text(), QStringLiteral("6.4 m"));

    // The hovered voxel: the middle of the frame is on the house.
    QVERIFY(test::showAndWaitForFrame(window));
    VtkView& view = window.view();
    const QPointF centre(view.width() / 2.0, view.height() / 2.0);
    test::sendMouse(&view, QEvent::MouseMove, centre, Qt::NoButton, Qt::NoButton);
    auto* hover = window.findChild<QLabel*>(QStringLiteral("hoverLabel"));
    QVERIFY(hover);
    const auto pick = window.toolController().pickAt(centre);
    QVERIFY(pick && !pick->onFloor);
    const QString index = QStringLiteral("%1, %2, %3").arg(pick->voxel.x).arg(pick->voxel.y).arg(pick->voxel.z);
    QVERIFY2(hover->text().startsWith(QStringLiteral("Voxel ") + index), qPrintable(hover->text()));
    QString path; // child index per level, root first
    for (int level = tree.levels() - 1; level >= 0; --level)
        path += QString::number(childIndex(std::uint32_t(pick->voxel.x), std::uint32_t(pick->voxel.y),
                                           std::uint32_t(pick->voxel.z), level));
    QVERIFY2(hover->text().endsWith(QStringLiteral("path ") + path), qPrintable(hover->text()));
}

void TestEditorStartup::titleShowsNameAndUnsavedMark()
{
    // (The unsaved mark after an edit is checked in TestPaintErase.)
    MainWindow window;
    window.start({});
    QCOMPARE(window.windowTitle(), QStringLiteral("sample.vxt[*] - Voxtree Editor"));
    QVERIFY(!window.isWindowModified());
}

QTEST_MAIN(TestEditorStartup)
#include "TestEditorStartup.moc"
