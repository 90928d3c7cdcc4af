#pragma once
// Helpers shared by the editor's GUI tests (not a test class): the GL
// format set-up every test's initMain() needs, answering modal dialogs from
// inside their event loop, synthetic mouse input and frame statistics.
// Waiting is always on a condition (QTest::qWaitFor), never a fixed sleep.

#include <MainWindow.h>
#include <VtkView.h>

#include <QApplication>
#include <QImage>
#include <QMouseEvent>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTest>
#include <QTimer>

#include <functional>

namespace voxtree::editor::test {

/// For QTEST_MAIN's initMain(): VTK's GL format, before QApplication exists;
/// QSettings (recent files) in a test location, never the user's.
inline void initGuiTestMain()
{
    QSurfaceFormat::setDefaultFormat(VtkView::defaultFormat());
    QStandardPaths::setTestModeEnabled(true);
    QCoreApplication::setOrganizationName(QStringLiteral("VoxtreeTests"));
}

/// Calls fn once on the first visible modal dialog of type T named `name`
/// (any name when empty). Modal dialogs run their own event loop, so the
/// answer must come from an event of that loop: a timer that looks for the
/// dialog. Create it before the action that opens the dialog.
template <class T> class WhenModal {
public:
    WhenModal(QString name, std::function<void(T*)> fn) : mName(std::move(name)), mFn(std::move(fn))
    {
        QObject::connect(&mTimer, &QTimer::timeout, [this] { poll(); });
        mTimer.start(5);
    }
    bool done() const { return mDone; }

private:
    void poll()
    {
        for (QWidget* w : QApplication::topLevelWidgets()) {
            T* dialog = qobject_cast<T*>(w);
            if (!dialog || !dialog->isVisible() || (!mName.isEmpty() && dialog->objectName() != mName))
                continue;
            mTimer.stop();
            mDone = true;
            mFn(dialog);
            return;
        }
    }

    QString mName;
    std::function<void(T*)> mFn;
    QTimer mTimer;
    bool mDone = false;
};

/// Shows the window and waits until the view has been exposed and drawn once.
inline bool showAndWaitForFrame(MainWindow& window)
{
    window.show();
    if (!QTest::qWaitForWindowExposed(&window))
        return false;
    VtkView& view = window.view();
    const std::uint64_t before = view.framesRendered();
    view.update();
    return QTest::qWaitFor([&] { return view.framesRendered() > before; });
}

/// Sets the view to `viewSize` (device-independent pixels), starts the
/// window on the bundled sample, shows it and waits until a frame of that
/// size has been drawn: the fixed starting point of the frame-comparing tests.
inline bool startSampleAt(MainWindow& window, QSize viewSize)
{
    window.view().setFixedSize(viewSize);
    window.start({});
    return showAndWaitForFrame(window) && QTest::qWaitFor([&] { return window.view().size() == viewSize; });
}

/// Puts the camera 1.5 m straight above the centre of the top face of
/// `voxel` and returns where that centre is on screen ((-1, -1) if nowhere).
inline QPoint lookDownOnTopFace(MainWindow& window, Index3 voxel)
{
    const GridFrame& frame = window.document().grid().frame();
    const double s = frame.voxelSize();
    const glm::dvec3 centre = frame.voxelMin(voxel + Index3{0, 1, 0}) + glm::dvec3(0.5 * s, 0.0, 0.5 * s);
    CameraState camera;
    camera.focalPoint = centre;
    camera.position = centre + glm::dvec3(0.0, 1.5, 0.0);
    camera.viewUp = {0.0, 0.0, 1.0};
    window.view().setCamera(camera);
    const std::optional<QPointF> p = window.view().project(centre);
    return p ? p->toPoint() : QPoint(-1, -1);
}

/// Waits until the status bar and Octree panel show the current document.
inline bool waitForStatistics(MainWindow& window)
{
    bool refreshed = false;
    auto c = QObject::connect(&window, &MainWindow::statisticsRefreshed, [&] { refreshed = true; });
    const bool ok = QTest::qWaitFor([&] { return refreshed; }, 5000);
    QObject::disconnect(c);
    return ok;
}

inline void sendMouse(QWidget* widget, QEvent::Type type, QPointF pos, Qt::MouseButton button, Qt::MouseButtons buttons,
                      Qt::KeyboardModifiers modifiers = {})
{
    QMouseEvent event(type, pos, widget->mapToGlobal(pos), button, buttons, modifiers);
    QApplication::sendEvent(widget, &event);
}

/// Fraction of pixels whose colour differs from `other`'s by more than
/// `threshold` on some channel (images of equal size).
inline double differingFraction(const QImage& a, const QImage& b, int threshold = 16)
{
    if (a.size() != b.size() || a.isNull())
        return 1.0;
    const QImage x = a.convertToFormat(QImage::Format_RGB32), y = b.convertToFormat(QImage::Format_RGB32);
    qint64 differing = 0;
    for (int row = 0; row < x.height(); ++row) {
        const QRgb* p = reinterpret_cast<const QRgb*>(x.constScanLine(row));
        const QRgb* q = reinterpret_cast<const QRgb*>(y.constScanLine(row));
        for (int col = 0; col < x.width(); ++col)
            if (std::abs(qRed(p[col]) - qRed(q[col])) > threshold ||
                std::abs(qGreen(p[col]) - qGreen(q[col])) > threshold ||
                std::abs(qBlue(p[col]) - qBlue(q[col])) > threshold)
                ++differing;
    }
    return double(differing) / double(qint64(x.width()) * x.height());
}

/// Number of distinct colours in the image, up to `cap`.
inline int distinctColours(const QImage& image, int cap = 64)
{
    const QImage x = image.convertToFormat(QImage::Format_RGB32);
    QList<QRgb> seen;
    for (int row = 0; row < x.height(); row += 2) {
        const QRgb* p = reinterpret_cast<const QRgb*>(x.constScanLine(row));
        for (int col = 0; col < x.width(); col += 2)
            if (!seen.contains(p[col])) {
                seen.append(p[col]);
                if (seen.size() >= cap)
                    return cap;
            }
    }
    return int(seen.size());
}

} // namespace voxtree::editor::test
