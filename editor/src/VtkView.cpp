#include "VtkView.h"

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QWheelEvent>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace voxtree::editor {

namespace {

constexpr double kDegreesPerPixel = 0.4;  ///< orbit speed
constexpr double kZoomPerWheelStep = 1.1; ///< one wheel notch (120 units) zooms by this factor

double radians(double degrees)
{
    return degrees * std::numbers::pi / 180.0;
}
double degrees(double radians)
{
    return radians * 180.0 / std::numbers::pi;
}

/// Unit vector from the focal point towards the camera.
glm::dvec3 directionFrom(double azimuthDegrees, double elevationDegrees)
{
    const double az = radians(azimuthDegrees), el = radians(elevationDegrees);
    return {std::sin(az) * std::cos(el), std::sin(el), -std::cos(az) * std::cos(el)};
}

glm::dvec3 toGlm(const double* v)
{
    return {v[0], v[1], v[2]};
}

} // namespace

struct VtkView::Impl {
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    vtkNew<vtkGenericRenderWindowInteractor> interactor;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkCallbackCommand> windowEvents;
    QOpenGLContext* context = nullptr;    ///< Qt's context, once initializeGL ran
    QSurface* surface = nullptr;          ///< the surface Qt makes it current on
    QMetaObject::Connection contextGoing; ///< context->aboutToBeDestroyed -> releaseGraphics
    bool ready = false;
    std::uint64_t frames = 0;

    enum class Drag { None, Tool, Orbit, Pan };
    Drag drag = Drag::None;
    QPointF last;

    /// VTK asks for its context through these events (notes, step 3): make
    /// it current with QOpenGLContext::makeCurrent(surface), never
    /// QOpenGLWidget::makeCurrent(), which rebinds Qt's framebuffer behind
    /// VTK's state cache.
    static void onWindowEvent(vtkObject*, unsigned long event, void* clientData, void* callData)
    {
        auto* self = static_cast<Impl*>(clientData);
        switch (event) {
        case vtkCommand::WindowMakeCurrentEvent:
            if (self->context && QOpenGLContext::currentContext() != self->context)
                self->context->makeCurrent(self->surface);
            break;
        case vtkCommand::WindowIsCurrentEvent:
            *static_cast<bool*>(callData) = self->context && QOpenGLContext::currentContext() == self->context;
            break;
        default:
            break;
        }
    }

    vtkCamera* camera() const { return renderer->GetActiveCamera(); }
};

QSurfaceFormat VtkView::defaultFormat()
{
    // Notes, step 1: OpenGL 3.2 core with depth and stencil buffers.
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 2);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setRedBufferSize(8);
    format.setGreenBufferSize(8);
    format.setBlueBufferSize(8);
    format.setAlphaBufferSize(8);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(8);
    format.setSamples(0);
    format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
    return format;
}

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent), d(std::make_unique<Impl>())
{
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);
    setMinimumSize(64, 64);

    d->window->SetReadyForRendering(false); // until initializeGL
    d->window->SetFrameBlitModeToNoBlit();  // paintGL blits into Qt's framebuffer
    d->window->SetMultiSamples(0);          // notes, step 7
    d->window->AddRenderer(d->renderer);
    d->interactor->SetRenderWindow(d->window);
    d->interactor->SetInteractorStyle(nullptr); // the camera is driven here, not by a VTK style
    d->interactor->EnableRenderOn();

    d->windowEvents->SetClientData(d.get());
    d->windowEvents->SetCallback(&Impl::onWindowEvent);
    d->window->AddObserver(vtkCommand::WindowMakeCurrentEvent, d->windowEvents);
    d->window->AddObserver(vtkCommand::WindowIsCurrentEvent, d->windowEvents);

    d->renderer->SetBackground(0.17, 0.18, 0.20);
    d->renderer->SetBackground2(0.32, 0.34, 0.38);
    d->renderer->GradientBackgroundOn();
    d->camera()->SetViewAngle(30.0);
}

VtkView::~VtkView()
{
    releaseGraphics();
}

vtkRenderer* VtkView::renderer() const
{
    return d->renderer;
}

void VtkView::makeRenderContextCurrent()
{
    if (d->context && QOpenGLContext::currentContext() != d->context)
        d->context->makeCurrent(d->surface);
}

void VtkView::releaseGraphics()
{
    if (!d->ready)
        return;
    QObject::disconnect(d->contextGoing); // this may run from the destructor: no later call
    makeRenderContextCurrent();
    d->window->Finalize(); // releases the GL objects of every renderer and prop
    d->window->SetReadyForRendering(false);
    d->ready = false;
    d->context = nullptr;
    d->surface = nullptr;
}

void VtkView::initializeGL()
{
    // Notes, step 2. Qt calls this again after it recreated the context (a
    // reparented widget): the old context's resources were released first.
    d->context = context();
    d->surface = context()->surface();
    d->contextGoing =
        connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &VtkView::releaseGraphics, Qt::DirectConnection);
    d->window->SetReadyForRendering(true);
    d->window->SetOwnContext(false);
    d->window->SetForceMaximumHardwareLineWidth(1);
    d->window->OpenGLInitContext();
    d->interactor->Enable();
    d->ready = true;
}

void VtkView::resizeGL(int w, int h)
{
    // Notes, step 4: VTK works in device pixels.
    const double ratio = devicePixelRatioF();
    const int dw = std::max(1, int(std::lround(w * ratio))), dh = std::max(1, int(std::lround(h * ratio)));
    d->window->SetSize(dw, dh);
    d->interactor->UpdateSize(dw, dh);
}

void VtkView::paintGL()
{
    if (!d->ready)
        return;
    d->renderer->ResetCameraClippingRange();
    // Notes, step 5: render (vtkGenericOpenGLRenderWindow::Render saves and
    // restores the GL state around it), then blit VTK's display framebuffer
    // into the widget's framebuffer.
    d->interactor->Render();

    vtkOpenGLState* state = d->window->GetState();
    state->Reset();
    state->Push();
    int* size = d->window->GetRenderFramebuffer()->GetLastSize();
    const int w = size[0], h = size[1];
    state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
    state->vtkglDrawBuffer(GL_COLOR_ATTACHMENT0);
    state->vtkglViewport(0, 0, w, h);
    state->vtkglScissor(0, 0, w, h);
    state->vtkglDisable(GL_SCISSOR_TEST);
    d->window->BlitDisplayFramebuffer(0, 0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    // Notes, step 6: VTK leaves alpha 0; set it to 1 so that the widget
    // (and grabFramebuffer's premultiplied image) shows the colours.
    state->vtkglColorMask(false, false, false, true);
    state->vtkglClearColor(0.f, 0.f, 0.f, 1.f);
    state->vtkglClear(GL_COLOR_BUFFER_BIT);
    state->vtkglColorMask(true, true, true, true);
    state->Pop();
    ++d->frames;
}

// ------------------------------------------------------------------ camera

CameraState VtkView::camera() const
{
    vtkCamera* c = d->camera();
    return {toGlm(c->GetPosition()), toGlm(c->GetFocalPoint()), toGlm(c->GetViewUp()), c->GetViewAngle()};
}

void VtkView::setCamera(const CameraState& s)
{
    vtkCamera* c = d->camera();
    c->SetPosition(s.position.x, s.position.y, s.position.z);
    c->SetFocalPoint(s.focalPoint.x, s.focalPoint.y, s.focalPoint.z);
    c->SetViewUp(s.viewUp.x, s.viewUp.y, s.viewUp.z);
    c->SetViewAngle(s.viewAngleDegrees);
    c->OrthogonalizeViewUp();
    emit cameraChanged();
    update();
}

void VtkView::frameBox(glm::dvec3 min, glm::dvec3 max)
{
    const glm::dvec3 centre = 0.5 * (min + max);
    const double radius = std::max(0.5 * glm::length(max - min), 1e-9);
    const double angle = d->camera()->GetViewAngle();
    // Fit the bounding sphere in the smaller of the two fields of view.
    const double aspect = height() > 0 ? double(width()) / double(height()) : 1.0;
    const double halfAngle = radians(angle) / 2.0;
    const double halfFit = aspect < 1.0 ? std::atan(std::tan(halfAngle) * aspect) : halfAngle;
    const double distance = radius / std::sin(halfFit);
    CameraState s;
    s.focalPoint = centre;
    s.position = centre + distance * directionFrom(kDefaultAzimuthDegrees, kDefaultElevationDegrees);
    s.viewUp = {0.0, 1.0, 0.0};
    s.viewAngleDegrees = angle;
    setCamera(s);
}

void VtkView::orbit(double azimuthDegrees, double elevationDegrees)
{
    CameraState s = camera();
    const glm::dvec3 v = s.position - s.focalPoint;
    const double r = glm::length(v);
    if (!(r > 0.0))
        return;
    const double el = degrees(std::asin(std::clamp(v.y / r, -1.0, 1.0)));
    const double az = degrees(std::atan2(v.x, -v.z));
    const double newEl = std::clamp(el + elevationDegrees, -kMaxElevationDegrees, kMaxElevationDegrees);
    s.position = s.focalPoint + r * directionFrom(az + azimuthDegrees, newEl);
    s.viewUp = {0.0, 1.0, 0.0};
    setCamera(s);
}

void VtkView::pan(QPointF pixels)
{
    CameraState s = camera();
    const glm::dvec3 forward = s.focalPoint - s.position;
    const double distance = glm::length(forward);
    if (!(distance > 0.0) || height() <= 0)
        return;
    const glm::dvec3 dir = forward / distance;
    const glm::dvec3 right = glm::normalize(glm::cross(dir, s.viewUp));
    const glm::dvec3 up = glm::cross(right, dir);
    const double metresPerPixel = 2.0 * distance * std::tan(radians(s.viewAngleDegrees) / 2.0) / double(height());
    const glm::dvec3 shift = (-pixels.x() * right + pixels.y() * up) * metresPerPixel;
    s.position += shift;
    s.focalPoint += shift;
    setCamera(s);
}

void VtkView::zoom(double factor)
{
    if (!(factor > 0.0))
        return;
    CameraState s = camera();
    s.position = s.focalPoint + (s.position - s.focalPoint) / factor;
    setCamera(s);
}

WorldRay VtkView::rayAt(QPointF pos) const
{
    const double w = std::max(1, width()), h = std::max(1, height());
    vtkCamera* c = d->camera();
    vtkMatrix4x4* m = c->GetCompositeProjectionTransformMatrix(w / h, -1.0, 1.0);
    vtkNew<vtkMatrix4x4> inverse;
    vtkMatrix4x4::Invert(m, inverse);
    const double x = 2.0 * pos.x() / w - 1.0, y = 1.0 - 2.0 * pos.y() / h;
    auto unproject = [&](double z) {
        double in[4] = {x, y, z, 1.0}, out[4];
        inverse->MultiplyPoint(in, out);
        return glm::dvec3(out[0], out[1], out[2]) / out[3];
    };
    const glm::dvec3 nearPoint = unproject(-1.0), farPoint = unproject(1.0);
    WorldRay ray;
    ray.direction = glm::normalize(farPoint - nearPoint);
    ray.origin = c->GetParallelProjection() ? nearPoint : toGlm(c->GetPosition());
    return ray;
}

std::optional<QPointF> VtkView::project(glm::dvec3 p) const
{
    const double w = std::max(1, width()), h = std::max(1, height());
    vtkMatrix4x4* m = d->camera()->GetCompositeProjectionTransformMatrix(w / h, -1.0, 1.0);
    double in[4] = {p.x, p.y, p.z, 1.0}, out[4];
    m->MultiplyPoint(in, out);
    if (!(out[3] > 0.0))
        return std::nullopt;
    const double x = out[0] / out[3], y = out[1] / out[3];
    return QPointF((x + 1.0) / 2.0 * w, (1.0 - y) / 2.0 * h);
}

std::uint64_t VtkView::framesRendered() const
{
    return d->frames;
}

bool VtkView::renderingReady() const
{
    return d->ready;
}

// ------------------------------------------------------------------- mouse

void VtkView::mousePressEvent(QMouseEvent* event)
{
    if (d->drag != Impl::Drag::None) {
        event->accept();
        return;
    }
    d->last = event->position();
    switch (event->button()) {
    case Qt::LeftButton:
        d->drag = Impl::Drag::Tool;
        emit toolPressed(event->position(), event->modifiers());
        break;
    case Qt::RightButton:
        d->drag = (event->modifiers() & Qt::ShiftModifier) ? Impl::Drag::Pan : Impl::Drag::Orbit;
        break;
    case Qt::MiddleButton:
        d->drag = Impl::Drag::Pan;
        break;
    default:
        QOpenGLWidget::mousePressEvent(event);
        return;
    }
    event->accept();
}

void VtkView::mouseMoveEvent(QMouseEvent* event)
{
    const QPointF delta = event->position() - d->last;
    d->last = event->position();
    switch (d->drag) {
    case Impl::Drag::Tool:
        emit toolDragged(event->position(), event->modifiers());
        emit hovered(event->position());
        break;
    case Impl::Drag::Orbit:
        orbit(-delta.x() * kDegreesPerPixel, delta.y() * kDegreesPerPixel);
        break;
    case Impl::Drag::Pan:
        pan(delta);
        break;
    case Impl::Drag::None:
        emit hovered(event->position());
        break;
    }
    event->accept();
}

void VtkView::mouseReleaseEvent(QMouseEvent* event)
{
    const bool ends =
        (d->drag == Impl::Drag::Tool && event->button() == Qt::LeftButton) ||
        (d->drag == Impl::Drag::Orbit && event->button() == Qt::RightButton) ||
        (d->drag == Impl::Drag::Pan && (event->button() == Qt::MiddleButton || event->button() == Qt::RightButton));
    if (!ends) {
        QOpenGLWidget::mouseReleaseEvent(event);
        return;
    }
    if (d->drag == Impl::Drag::Tool)
        emit toolReleased(event->position());
    d->drag = Impl::Drag::None;
    event->accept();
}

void VtkView::wheelEvent(QWheelEvent* event)
{
    const double steps = event->angleDelta().y() / 120.0;
    if (steps != 0.0)
        zoom(std::pow(kZoomPerWheelStep, steps));
    event->accept();
}

} // namespace voxtree::editor
