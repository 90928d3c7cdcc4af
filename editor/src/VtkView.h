#pragma once
// The bridge between Qt 6 and VTK: a QOpenGLWidget that drives a
// vtkGenericOpenGLRenderWindow in Qt's context (Debian's VTK Qt widget is
// built for Qt 5 and cannot be used). The recipe, step by step, is in
// /work/shared/QT6-VTK-NOTES.md; VtkView.cpp follows it and says where.
//
// Mouse bindings (the left button belongs to the active tool):
//   right drag          orbit (turntable around the world's +y axis)
//   middle drag,
//   shift + right drag  pan
//   wheel               zoom towards the focal point
// Left-button presses, drags and releases, and plain mouse moves, are
// reported as signals in widget coordinates (logical pixels).
//
// No VTK header is included here: VTK stays private to the editor library
// (tests include this header with Qt and the core only).

#include <QOpenGLWidget>
#include <QPointF>
#include <QSurfaceFormat>

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <optional>

class vtkRenderer;

namespace voxtree::editor {

/// A camera, world units (metres).
struct CameraState {
    glm::dvec3 position{0.0, 0.0, 1.0};
    glm::dvec3 focalPoint{0.0};
    glm::dvec3 viewUp{0.0, 1.0, 0.0};
    double viewAngleDegrees = 30.0; ///< vertical field of view
};

/// A world ray; direction is unit length.
struct WorldRay {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};
};

class VtkView : public QOpenGLWidget {
    Q_OBJECT
public:
    /// Default direction of view: azimuth and elevation of the camera seen
    /// from the focal point (azimuth 0 looks along +z, from the -z side).
    static constexpr double kDefaultAzimuthDegrees = -35.0;
    static constexpr double kDefaultElevationDegrees = 30.0;
    /// Elevation is kept inside +-kMaxElevationDegrees while orbiting, so
    /// the turntable never flips over the pole.
    static constexpr double kMaxElevationDegrees = 89.0;

    /// The format VTK needs (OpenGL 3.2 core, depth and stencil, no
    /// multisampling). Call QSurfaceFormat::setDefaultFormat with it BEFORE
    /// the QApplication is created.
    static QSurfaceFormat defaultFormat();

    explicit VtkView(QWidget* parent = nullptr);
    ~VtkView() override;

    /// The renderer that holds the scene's actors (never null).
    vtkRenderer* renderer() const;
    /// Makes Qt's context current for VTK work outside paintGL (releasing
    /// graphics resources); a no-op before the first initializeGL.
    void makeRenderContextCurrent();

    CameraState camera() const;
    void setCamera(const CameraState& camera);
    /// Points the camera at the box's centre from the default direction, far
    /// enough that the box's bounding sphere fits the view.
    void frameBox(glm::dvec3 min, glm::dvec3 max);
    /// Turntable orbit by the given angles (azimuth, elevation).
    void orbit(double azimuthDegrees, double elevationDegrees);
    /// Moves camera and focal point so the scene follows a drag of `pixels`.
    void pan(QPointF pixels);
    /// Divides the distance to the focal point by `factor` (> 1 zooms in).
    void zoom(double factor);

    /// The ray from the eye through widget point `pos` (logical pixels,
    /// origin top-left; pixel (i, j) covers [i, i + 1) x [j, j + 1)).
    WorldRay rayAt(QPointF pos) const;
    /// Where world point `p` appears in widget coordinates; nullopt when it
    /// is behind the eye.
    std::optional<QPointF> project(glm::dvec3 p) const;

    /// Frames rendered so far (paintGL calls that drew), for tests waiting
    /// on a repaint.
    std::uint64_t framesRendered() const;
    /// True once initializeGL has set VTK up in Qt's context.
    bool renderingReady() const;

signals:
    void toolPressed(QPointF pos, Qt::KeyboardModifiers modifiers);
    void toolDragged(QPointF pos, Qt::KeyboardModifiers modifiers);
    void toolReleased(QPointF pos);
    /// The mouse moved with no button held (or the left one, after toolDragged).
    void hovered(QPointF pos);
    void cameraChanged();

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

private:
    void releaseGraphics();

    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace voxtree::editor
