// Paint and Erase through the mouse: QTest clicks on the screen position of
// a known voxel face of the sample scene (the top of the chimney, then a
// strip of the floor slab), with the camera straight above so the click
// lands well inside the face. Checks the exact voxel sets after each click,
// after undo and after redo, that a drag is one undo step, and that an edit
// rebuilds only the chunk it touched.
#include "EditorTestSupport.h"

#include <ToolController.h>
#include <VoxelScene.h>

#include <QAction>
#include <QSpinBox>

#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

// The sample's chimney is voxels (80..85, 50..70, 40..45); nothing is above it.
constexpr Index3 kChimneyTop{82, 70, 42};
constexpr Index3 kAboveChimney{82, 71, 42};

} // namespace

class TestPaintErase : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void init();
    void cleanup();
    void clickPaintsTheVoxelOnTheFace();
    void clickErasesTheVoxel();
    void undoRedoRestoreExactSets();
    void dragIsOneUndoStep();
    void editsAreDrawn();
    void brushPaintsAndErasesItsFootprint();

private:
    QPoint lookDownOnTopFace(Index3 voxel) { return test::lookDownOnTopFace(*mWindow, voxel); }
    void useTool(const char* name);
    void click(QPoint p) { QTest::mouseClick(&mWindow->view(), Qt::LeftButton, {}, p); }
    const Octree& tree() const { return mWindow->document().tree(); }

    std::unique_ptr<MainWindow> mWindow;
};

void TestPaintErase::init()
{
    mWindow = std::make_unique<MainWindow>();
    mWindow->start({});
    QVERIFY(test::showAndWaitForFrame(*mWindow));
}

void TestPaintErase::cleanup()
{
    mWindow->undoStack().setClean(); // no "save changes?" on the way out
    mWindow.reset();
}

void TestPaintErase::useTool(const char* name)
{
    auto* action = mWindow->findChild<QAction*>(QLatin1String(name));
    QVERIFY2(action, name);
    action->trigger();
    QVERIFY(action->isChecked());
}

void TestPaintErase::clickPaintsTheVoxelOnTheFace()
{
    useTool("toolPaint");
    const Octree before = tree();
    QVERIFY(tree().isSolid(kChimneyTop.x, kChimneyTop.y, kChimneyTop.z));
    QVERIFY(!tree().isSolid(kAboveChimney.x, kAboveChimney.y, kAboveChimney.z));
    const QPoint p = lookDownOnTopFace(kChimneyTop);
    QVERIFY(mWindow->view().rect().contains(p));

    click(p);
    Octree expected = before;
    expected.setSolid(kAboveChimney.x, kAboveChimney.y, kAboveChimney.z, true);
    QVERIFY(tree() == expected);
    QCOMPARE(mWindow->undoStack().count(), 1);
    QVERIFY(mWindow->isWindowModified());
    // Voxel (82, 71, 42) is inside its chunk: only that chunk was rebuilt.
    QCOMPARE(mWindow->scene().lastRebuiltChunks(), std::size_t(1));

    mWindow->undoStack().undo();
    QVERIFY(tree() == before);
    QVERIFY(!mWindow->isWindowModified());
}

void TestPaintErase::clickErasesTheVoxel()
{
    useTool("toolErase");
    const Octree before = tree();
    const QPoint p = lookDownOnTopFace(kChimneyTop);
    click(p);
    Octree expected = before;
    expected.setSolid(kChimneyTop.x, kChimneyTop.y, kChimneyTop.z, false);
    QVERIFY(tree() == expected);
    // The next click goes one voxel deeper.
    click(p);
    expected.setSolid(kChimneyTop.x, kChimneyTop.y - 1, kChimneyTop.z, false);
    QVERIFY(tree() == expected);
    QCOMPARE(mWindow->undoStack().count(), 2);
}

void TestPaintErase::undoRedoRestoreExactSets()
{
    const QPoint p = lookDownOnTopFace(kChimneyTop);
    std::vector<Octree> states{tree()};
    useTool("toolPaint");
    click(p); // adds (82, 71, 42)
    states.push_back(tree());
    useTool("toolErase");
    click(p); // removes it again
    states.push_back(tree());
    click(p); // removes (82, 70, 42)
    states.push_back(tree());
    QVERIFY(states[1] != states[0]);
    QVERIFY(states[2] == states[0]);
    QVERIFY(states[3] != states[0]);
    QCOMPARE(mWindow->undoStack().count(), 3);

    QAction* undo = mWindow->findChild<QAction*>(QStringLiteral("actionUndo"));
    QAction* redo = mWindow->findChild<QAction*>(QStringLiteral("actionRedo"));
    QVERIFY(undo && redo);
    for (int i = 2; i >= 0; --i) {
        undo->trigger();
        QVERIFY2(tree() == states[std::size_t(i)], qPrintable(QStringLiteral("after undo to state %1").arg(i)));
        QCOMPARE(tree().solidVoxelCount(), states[std::size_t(i)].solidVoxelCount());
    }
    QVERIFY(!undo->isEnabled());
    QVERIFY(!mWindow->isWindowModified());
    for (int i = 1; i <= 3; ++i) {
        redo->trigger();
        QVERIFY2(tree() == states[std::size_t(i)], qPrintable(QStringLiteral("after redo to state %1").arg(i)));
    }
    QVERIFY(!redo->isEnabled());
}

void TestPaintErase::dragIsOneUndoStep()
{
    useTool("toolPaint");
    const Octree before = tree();
    // The floor slab (y 0..1) in front of the house: a strip of 9 top faces.
    std::vector<QPoint> points;
    const QPoint first = lookDownOnTopFace({12, 1, 16});
    const GridFrame& frame = mWindow->document().grid().frame();
    for (std::int64_t z = 12; z <= 20; ++z) {
        const glm::dvec3 c = frame.voxelMin({12, 2, z}) + glm::dvec3(0.5, 0.0, 0.5) * frame.voxelSize();
        const std::optional<QPointF> p = mWindow->view().project(c);
        QVERIFY(p && mWindow->view().rect().contains(p->toPoint()));
        points.push_back(p->toPoint());
    }
    QVERIFY(points[4] == first);

    VtkView* view = &mWindow->view();
    test::sendMouse(view, QEvent::MouseButtonPress, points.front(), Qt::LeftButton, Qt::LeftButton);
    for (std::size_t i = 1; i < points.size(); ++i)
        test::sendMouse(view, QEvent::MouseMove, points[i], Qt::NoButton, Qt::LeftButton);
    test::sendMouse(view, QEvent::MouseButtonRelease, points.back(), Qt::LeftButton, Qt::NoButton);

    Octree expected = before;
    for (std::int64_t z = 12; z <= 20; ++z)
        expected.setSolid(12, 2, z, true);
    QVERIFY(tree() == expected);
    QCOMPARE(mWindow->undoStack().count(), 1);
    QVERIFY(!mWindow->toolController().strokeActive());

    mWindow->undoStack().undo();
    QVERIFY(tree() == before);
    mWindow->undoStack().redo();
    QVERIFY(tree() == expected);

    // A second stroke is a second undo step.
    test::sendMouse(view, QEvent::MouseButtonPress, points.front(), Qt::LeftButton, Qt::LeftButton);
    test::sendMouse(view, QEvent::MouseButtonRelease, points.front(), Qt::LeftButton, Qt::NoButton);
    QCOMPARE(mWindow->undoStack().count(), 2);
}

void TestPaintErase::editsAreDrawn()
{
    // An empty scene: Paint on the grid's floor, then Erase; the frame shows
    // the voxel where it was clicked, then exactly what it showed before.
    auto* newScene = mWindow->findChild<QAction*>(QStringLiteral("actionNew"));
    QVERIFY(newScene);
    mWindow->undoStack().setClean();
    newScene->trigger();
    QVERIFY(tree().empty());
    QCOMPARE(mWindow->scene().chunkCount(), std::size_t(0));
    const Index3 v{64, 0, 64};
    const GridFrame& frame = mWindow->document().grid().frame();
    const glm::dvec3 target = frame.voxelMin(v) + glm::dvec3(0.5, 0.0, 0.5) * frame.voxelSize();
    CameraState camera; // from above, at an angle: top and two sides of the voxel show
    camera.focalPoint = target;
    camera.position = target + glm::dvec3(-0.6, 1.0, -0.9);
    mWindow->view().setCamera(camera);
    const std::optional<QPointF> p = mWindow->view().project(target);
    QVERIFY(p && mWindow->view().rect().contains(p->toPoint()));
    const QPoint at = p->toPoint();
    const QImage before = mWindow->view().grabFramebuffer();

    useTool("toolPaint");
    click(at);
    QVERIFY(tree().isSolid(v.x, v.y, v.z));
    QCOMPARE(tree().solidVoxelCount(), std::uint64_t(1));
    QCOMPARE(mWindow->scene().chunkCount(), std::size_t(1));
    QCOMPARE(mWindow->scene().faceCount(), std::uint64_t(6));
    const QImage painted = mWindow->view().grabFramebuffer();
    QVERIFY2(painted.pixel(at) != before.pixel(at), "the painted voxel is not drawn where it was clicked");

    useTool("toolErase");
    click(at);
    QVERIFY(tree().empty());
    QCOMPARE(mWindow->scene().chunkCount(), std::size_t(0)); // the chunk's actor is gone
    const QImage erased = mWindow->view().grabFramebuffer();
    QCOMPARE(erased.pixel(at), before.pixel(at));
    QCOMPARE(test::differingFraction(erased, before, 0), 0.0);
}

void TestPaintErase::brushPaintsAndErasesItsFootprint()
{
    // Radius 2 through the toolbar's spin box, the cube shape from the
    // Tools menu; one click paints the cube centred above the chimney, in
    // one undo step.
    auto* radius = mWindow->findChild<QSpinBox*>(QStringLiteral("brushRadiusSpin"));
    QVERIFY(radius);
    radius->setValue(2);
    QCOMPARE(mWindow->toolController().brush().radius, 2);
    useTool("actionBrushCube");
    useTool("toolPaint");
    const Octree before = tree();
    const QPoint p = lookDownOnTopFace(kChimneyTop);
    click(p);
    Octree expected = before;
    for (std::int64_t z = -2; z <= 2; ++z)
        for (std::int64_t y = -2; y <= 2; ++y)
            for (std::int64_t x = -2; x <= 2; ++x)
                expected.setSolid(kAboveChimney.x + x, kAboveChimney.y + y, kAboveChimney.z + z, true);
    QVERIFY(tree() == expected);
    QCOMPARE(mWindow->undoStack().count(), 1);

    // The sphere of radius 1 from the menu's shortcut-less action and "[":
    // Erase at the chimney's top removes the 3^3 cube around it less its
    // corners.
    useTool("actionBrushSphere");
    auto* smaller = mWindow->findChild<QAction*>(QStringLiteral("actionBrushSmaller"));
    QVERIFY(smaller);
    smaller->trigger();
    QCOMPARE(radius->value(), 1);
    QVERIFY(mWindow->toolController().brush().shape == BrushShape::Sphere);
    mWindow->undoStack().undo();
    QVERIFY(tree() == before);
    useTool("toolErase");
    lookDownOnTopFace(kChimneyTop);
    click(p);
    expected = before;
    const Index3 c = kChimneyTop;
    for (std::int64_t z = -1; z <= 1; ++z)
        for (std::int64_t y = -1; y <= 1; ++y)
            for (std::int64_t x = -1; x <= 1; ++x)
                if (x == 0 || y == 0 || z == 0) // the 3^3 cube without its 8 corners
                    expected.setSolid(c.x + x, c.y + y, c.z + z, false);
    QVERIFY(tree() == expected);
    mWindow->undoStack().undo();
    QVERIFY(tree() == before);
    mWindow->undoStack().redo();
    QVERIFY(tree() == expected);
}

QTEST_MAIN(TestPaintErase)
#include "TestPaintErase.moc"
