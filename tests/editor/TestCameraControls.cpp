// The camera bindings of the view, through mouse events: right drag orbits
// (turntable: the focal point stays, the distance stays, the elevation is
// clamped below the pole), middle drag and Shift + right drag pan, the
// wheel zooms; the left button never moves the camera; View > Reset Camera
// goes back to the default view. And the ray under a pixel goes through
// what project() says is there.
#include "EditorTestSupport.h"

#include <QAction>
#include <QWheelEvent>

#include <glm/geometric.hpp>

#include <cmath>
#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

bool near(glm::dvec3 a, glm::dvec3 b, double tolerance = 1e-9)
{
    return glm::length(a - b) <= tolerance * std::max(1.0, glm::length(a));
}

double elevationDegrees(const CameraState& c)
{
    const glm::dvec3 v = c.position - c.focalPoint;
    return std::asin(v.y / glm::length(v)) * 180.0 / 3.14159265358979323846;
}

} // namespace

class TestCameraControls : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void init();
    void cleanup() { mWindow.reset(); }
    void rightDragOrbits();
    void orbitStopsBeforeThePole();
    void middleAndShiftRightDragPan_data();
    void middleAndShiftRightDragPan();
    void wheelZooms();
    void leftDragLeavesTheCameraAlone();
    void resetCameraRestoresTheDefaultView();
    void rayAndProjectionAgree();

private:
    void drag(Qt::MouseButton button, QPointF from, QPointF to, Qt::KeyboardModifiers modifiers = {})
    {
        VtkView* view = &mWindow->view();
        test::sendMouse(view, QEvent::MouseButtonPress, from, button, button, modifiers);
        test::sendMouse(view, QEvent::MouseMove, (from + to) / 2, Qt::NoButton, button, modifiers);
        test::sendMouse(view, QEvent::MouseMove, to, Qt::NoButton, button, modifiers);
        test::sendMouse(view, QEvent::MouseButtonRelease, to, button, Qt::NoButton, modifiers);
    }
    QPointF centre() const { return {mWindow->view().width() / 2.0, mWindow->view().height() / 2.0}; }

    std::unique_ptr<MainWindow> mWindow;
};

void TestCameraControls::init()
{
    mWindow = std::make_unique<MainWindow>();
    mWindow->start({});
    QVERIFY(test::showAndWaitForFrame(*mWindow));
}

void TestCameraControls::rightDragOrbits()
{
    const CameraState before = mWindow->view().camera();
    const std::uint64_t frames = mWindow->view().framesRendered();
    drag(Qt::RightButton, centre(), centre() + QPointF(60, 0));
    const CameraState after = mWindow->view().camera();
    QVERIFY(near(after.focalPoint, before.focalPoint));
    QVERIFY(!near(after.position, before.position, 1e-3));
    QCOMPARE(glm::length(after.position - after.focalPoint), glm::length(before.position - before.focalPoint));
    QVERIFY(std::abs(elevationDegrees(after) - elevationDegrees(before)) < 1e-6); // horizontal drag: azimuth only
    QCOMPARE(mWindow->undoStack().count(), 0);
    QVERIFY(QTest::qWaitFor([&] { return mWindow->view().framesRendered() > frames; })); // and it repaints
}

void TestCameraControls::orbitStopsBeforeThePole()
{
    drag(Qt::RightButton, centre(), centre() + QPointF(0, 1000)); // far more than 90 degrees
    const double el = elevationDegrees(mWindow->view().camera());
    QVERIFY2(std::abs(el - VtkView::kMaxElevationDegrees) < 1e-6, qPrintable(QString::number(el)));
    drag(Qt::RightButton, centre(), centre() - QPointF(0, 3000));
    QVERIFY(std::abs(elevationDegrees(mWindow->view().camera()) + VtkView::kMaxElevationDegrees) < 1e-6);
}

void TestCameraControls::middleAndShiftRightDragPan_data()
{
    QTest::addColumn<int>("button");
    QTest::addColumn<int>("modifiers");
    QTest::newRow("middle") << int(Qt::MiddleButton) << int(Qt::NoModifier);
    QTest::newRow("shift + right") << int(Qt::RightButton) << int(Qt::ShiftModifier);
}

void TestCameraControls::middleAndShiftRightDragPan()
{
    QFETCH(int, button);
    QFETCH(int, modifiers);
    const CameraState before = mWindow->view().camera();
    // The point under the cursor follows the cursor: the focal point, at
    // the centre, ends where the drag ended.
    const QPointF to = centre() + QPointF(40, -25);
    drag(Qt::MouseButton(button), centre(), to, Qt::KeyboardModifiers(modifiers));
    const CameraState after = mWindow->view().camera();
    QVERIFY(near(after.position - after.focalPoint, before.position - before.focalPoint, 1e-9));
    const std::optional<QPointF> p = mWindow->view().project(before.focalPoint);
    QVERIFY(p);
    QVERIFY2(std::abs(p->x() - to.x()) < 0.5 && std::abs(p->y() - to.y()) < 0.5,
             qPrintable(QStringLiteral("%1, %2").arg(p->x()).arg(p->y())));
}

void TestCameraControls::wheelZooms()
{
    const CameraState before = mWindow->view().camera();
    const double d0 = glm::length(before.position - before.focalPoint);
    QWheelEvent in(centre(), mWindow->view().mapToGlobal(centre()), QPoint(), QPoint(0, 120), Qt::NoButton,
                   Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(&mWindow->view(), &in);
    const CameraState after = mWindow->view().camera();
    QVERIFY(near(after.focalPoint, before.focalPoint));
    QVERIFY(std::abs(glm::length(after.position - after.focalPoint) - d0 / 1.1) < 1e-9 * d0);
    QWheelEvent out(centre(), mWindow->view().mapToGlobal(centre()), QPoint(), QPoint(0, -120), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(&mWindow->view(), &out);
    QVERIFY(std::abs(glm::length(mWindow->view().camera().position - before.focalPoint) - d0) < 1e-9 * d0);
}

void TestCameraControls::leftDragLeavesTheCameraAlone()
{
    const CameraState before = mWindow->view().camera();
    drag(Qt::LeftButton, centre(), centre() + QPointF(30, 30));
    const CameraState after = mWindow->view().camera();
    QVERIFY(near(after.position, before.position) && near(after.focalPoint, before.focalPoint));
    QCOMPARE(mWindow->undoStack().count(), 1); // the Paint tool got it
    mWindow->undoStack().undo();
}

void TestCameraControls::resetCameraRestoresTheDefaultView()
{
    const CameraState initial = mWindow->view().camera();
    drag(Qt::RightButton, centre(), centre() + QPointF(80, 40));
    drag(Qt::MiddleButton, centre(), centre() + QPointF(-30, 10));
    QVERIFY(!near(mWindow->view().camera().position, initial.position, 1e-3));
    auto* reset = mWindow->findChild<QAction*>(QStringLiteral("actionResetCamera"));
    QVERIFY(reset);
    QCOMPARE(reset->shortcut(), QKeySequence(Qt::Key_Home));
    reset->trigger();
    QVERIFY(near(mWindow->view().camera().position, initial.position));
    QVERIFY(near(mWindow->view().camera().focalPoint, initial.focalPoint));
}

void TestCameraControls::rayAndProjectionAgree()
{
    VtkView& view = mWindow->view();
    const glm::dvec3 points[] = {{0.3, 1.2, -0.7}, {-2.0, 0.1, 2.5}, {1.0, 3.0, 1.0}};
    for (const glm::dvec3& w : points) {
        const std::optional<QPointF> p = view.project(w);
        QVERIFY(p);
        const WorldRay ray = view.rayAt(*p);
        QVERIFY(std::abs(glm::length(ray.direction) - 1.0) < 1e-12);
        // The point lies on the ray, in front of the eye.
        const double t = glm::dot(w - ray.origin, ray.direction);
        QVERIFY(t > 0.0);
        QVERIFY2(glm::length(ray.origin + t * ray.direction - w) < 1e-9 * t, "the ray misses the projected point");
    }
}

QTEST_MAIN(TestCameraControls)
#include "TestCameraControls.moc"
