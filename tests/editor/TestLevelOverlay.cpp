// The level overlay (editor/src/LevelOverlay.h) through the real window:
// View > Level Overlay > Level N changes the frame only inside the screen
// projection of that level's node boxes and turning it off restores the
// frame exactly; the Octree panel's Level checkbox and the View action stay
// in step; a level over LevelOverlay::kMaxBoxes is refused with a message;
// the overlay follows an edit and a new document.
#include "EditorTestSupport.h"

#include <LevelOverlay.h>
#include <OctreePanel.h>

#include <QAction>
#include <QStatusBar>
#include <QTableWidget>

#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

constexpr QSize kViewSize(480, 360);

/// Every other voxel on every axis: 64^3 isolated voxels at level 0.
Project checkerboard()
{
    Project p;
    p.grid = VoxelGrid(7, GridFrame(0.05, {-64, 0, -64}));
    Octree::Cursor cursor;
    for (std::int64_t z = 0; z < 128; z += 2)
        for (std::int64_t y = 0; y < 128; y += 2)
            for (std::int64_t x = 0; x < 128; x += 2)
                p.grid.tree().setSolid(cursor, x, y, z, true);
    return p;
}

} // namespace

class TestLevelOverlay : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void init();
    void cleanup();
    void overlayDrawsTheLevelsBoxesAndOffRestores();
    void panelAndMenuStayInStep();
    void levelOverTheCapIsRefused();
    void followsEditsAndNewDocuments();

private:
    QAction* levelAction(int level) const
    {
        return mWindow->findChild<QAction*>(QStringLiteral("actionOverlayLevel%1").arg(level));
    }
    QTableWidgetItem* panelItem(int level) const
    {
        OctreePanel& panel = mWindow->octreePanel();
        return panel.table()->item(panel.rowOfLevel(level), OctreePanel::LevelColumn);
    }
    QImage frame() const { return mWindow->view().grabFramebuffer().convertToFormat(QImage::Format_RGB32); }
    /// The union of the screen rectangles of the level's boxes (their 8
    /// corners projected), in device pixels, grown by `margin`.
    QRegion projectedBoxes(int level, int margin) const;

    std::unique_ptr<MainWindow> mWindow;
};

void TestLevelOverlay::init()
{
    mWindow = std::make_unique<MainWindow>();
    QVERIFY(test::startSampleAt(*mWindow, kViewSize));
    // The panel shows the sample (7 levels: 8 rows and the totals).
    QTRY_COMPARE(mWindow->octreePanel().table()->rowCount(), mWindow->document().grid().levels() + 2);
    mWindow->resetCamera();
}

void TestLevelOverlay::cleanup()
{
    mWindow->undoStack().setClean();
    mWindow.reset();
}

QRegion TestLevelOverlay::projectedBoxes(int level, int margin) const
{
    const GridFrame& frame = mWindow->document().grid().frame();
    const double dpr = mWindow->view().devicePixelRatioF();
    QRegion region;
    mWindow->document().tree().forEachNode(level, [&](const Octree::Node& n) {
        const Index3 lo = n.bounds.min, hi = n.bounds.max + Index3{1, 1, 1};
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        for (int k = 0; k < 8; ++k) {
            const glm::dvec3 w = frame.voxelMin({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
            const std::optional<QPointF> p = mWindow->view().project(w);
            QVERIFY(p);
            x0 = std::min(x0, p->x() * dpr), x1 = std::max(x1, p->x() * dpr);
            y0 = std::min(y0, p->y() * dpr), y1 = std::max(y1, p->y() * dpr);
        }
        region += QRectF(QPointF(x0, y0), QPointF(x1, y1)).toAlignedRect().adjusted(-margin, -margin, margin, margin);
    });
    return region;
}

void TestLevelOverlay::overlayDrawsTheLevelsBoxesAndOffRestores()
{
    for (int level : {5, 3, 1}) {
        const QImage before = frame();
        QAction* action = levelAction(level);
        QVERIFY(action);
        QVERIFY(!action->isChecked());
        action->trigger();
        QVERIFY(action->isChecked());
        QVERIFY(mWindow->levelOverlay().isShown(level));
        QCOMPARE(mWindow->levelOverlay().boxCount(level),
                 mWindow->document().tree().nodesPerLevel()[std::size_t(level)]);
        const QImage shown = frame();

        const QRegion boxes = projectedBoxes(level, 3);
        qint64 inside = 0, outside = 0;
        for (int y = 0; y < shown.height(); ++y)
            for (int x = 0; x < shown.width(); ++x)
                if (shown.pixel(x, y) != before.pixel(x, y))
                    ++(boxes.contains(QPoint(x, y)) ? inside : outside);
        QVERIFY2(outside == 0,
                 qPrintable(QStringLiteral("level %1: %2 pixels changed outside the boxes").arg(level).arg(outside)));
        QVERIFY2(inside > 200, qPrintable(QStringLiteral("level %1: only %2 pixels changed").arg(level).arg(inside)));

        action->trigger();
        QVERIFY(!mWindow->levelOverlay().isShown(level));
        QCOMPARE(test::differingFraction(frame(), before, 0), 0.0);
    }
}

void TestLevelOverlay::panelAndMenuStayInStep()
{
    // The user ticks level 4 in the panel: the overlay and the menu follow.
    QTableWidgetItem* item = panelItem(4);
    QVERIFY(item);
    QVERIFY(item->flags() & Qt::ItemIsUserCheckable);
    QCOMPARE(item->checkState(), Qt::Unchecked);
    item->setCheckState(Qt::Checked); // what a click on the checkbox does
    QVERIFY(mWindow->levelOverlay().isShown(4));
    QVERIFY(levelAction(4)->isChecked());
    // Two levels at once.
    levelAction(2)->trigger();
    QCOMPARE(panelItem(2)->checkState(), Qt::Checked);
    QCOMPARE(mWindow->levelOverlay().shownLevels(), (std::vector<int>{2, 4}));
    // The menu turns level 4 off: the panel follows, and keeps it after a refresh.
    levelAction(4)->trigger();
    QCOMPARE(panelItem(4)->checkState(), Qt::Unchecked);
    mWindow->octreePanel().refresh(mWindow->document().tree(), mWindow->document().grid().frame().voxelSize());
    QCOMPARE(panelItem(4)->checkState(), Qt::Unchecked);
    QCOMPARE(panelItem(2)->checkState(), Qt::Checked);
    panelItem(2)->setCheckState(Qt::Unchecked);
    QVERIFY(!levelAction(2)->isChecked());
    QVERIFY(mWindow->levelOverlay().shownLevels().empty());
}

void TestLevelOverlay::levelOverTheCapIsRefused()
{
    mWindow->document().replace(checkerboard(), QString(), QStringLiteral("checkerboard.vxt"));
    const std::uint64_t voxels = mWindow->document().tree().nodesPerLevel()[0];
    QCOMPARE(voxels, std::uint64_t(64 * 64 * 64));
    QVERIFY(voxels > LevelOverlay::kMaxBoxes);
    QVERIFY(test::showAndWaitForFrame(*mWindow));
    const QImage before = frame();

    levelAction(0)->trigger();
    QVERIFY(!levelAction(0)->isChecked());
    QVERIFY(!mWindow->levelOverlay().isShown(0));
    QTRY_COMPARE(panelItem(0)->checkState(), Qt::Unchecked);
    const QString message = mWindow->statusBar()->currentMessage();
    QVERIFY2(message.contains(QStringLiteral("limit")) && message.contains(QLocale().toString(qulonglong(voxels))),
             qPrintable(message));
    QCOMPARE(test::differingFraction(frame(), before, 0), 0.0);

    // The window goes on working: level 2 (one node per 4^3 voxels: 32^3) is shown.
    levelAction(2)->trigger();
    QVERIFY(levelAction(2)->isChecked());
    QCOMPARE(mWindow->levelOverlay().boxCount(2), std::uint64_t(32 * 32 * 32));
}

void TestLevelOverlay::followsEditsAndNewDocuments()
{
    levelAction(2)->trigger();
    const std::uint64_t before = mWindow->levelOverlay().boxCount(2);
    // A voxel far from everything else makes a new level-2 node.
    const std::vector<VoxelChange> change{{{2, 120, 2}, true}};
    mWindow->document().apply(change);
    QTRY_COMPARE(mWindow->levelOverlay().boxCount(2), before + 1);
    QCOMPARE(mWindow->levelOverlay().boxCount(2), mWindow->document().tree().nodesPerLevel()[2]);

    // File > New: an empty 7-level scene; level 2 stays shown, with no boxes.
    mWindow->undoStack().setClean();
    mWindow->findChild<QAction*>(QStringLiteral("actionNew"))->trigger();
    QVERIFY(mWindow->document().tree().empty());
    QVERIFY(mWindow->levelOverlay().isShown(2));
    QCOMPARE(mWindow->levelOverlay().boxCount(2), std::uint64_t(0));
    QVERIFY(levelAction(2) && levelAction(2)->isChecked());
    QTRY_COMPARE(panelItem(2)->checkState(), Qt::Checked);
}

QTEST_MAIN(TestLevelOverlay)
#include "TestLevelOverlay.moc"
