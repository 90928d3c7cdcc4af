#pragma once
// View > AO Shading (objectName "actionAoShading"): the voxel faces shaded
// by their ambient occlusion (voxtree::AmbientOcclusion, default settings:
// cones). The controller between the toggle, the Document's AO and the
// VoxelScene.
//
// On: computes the AO of a copy of the tree in a BackgroundTask (progress,
// Cancel); when it ends, the Document gets it and the scene is rebuilt with
// shades. Cancel (or a failure) turns the toggle back off; the scene was
// never touched. Off: drops the Document's AO and rebuilds plain.
// Edits while on: every voxelsChanged batch adds its bounding box to the
// pending boxes and starts a 0 ms timer, so a burst of edits (a stroke's
// moves, an undo) becomes one update: AmbientOcclusion::recompute of a copy
// of the tree for the pending boxes, on a worker thread without a dialog
// (the window keeps painting), then, back on the GUI thread,
// Document::applyAoUpdate and rebuilding the chunks within
// influenceRadius() of those boxes. Edits made meanwhile stay pending and
// start the next update when it ends, so the AO catches up with a stroke
// (each update is exact for the tree it copied; until it lands, faces of
// new voxels are drawn unoccluded, the status bar says "Updating ambient
// occlusion..." with its progress, and turning shading off cancels it).
// Edits made while the first compute
// runs are kept pending and updated the same way after it. flush() (before
// a save) drops a running update and brings the AO up to date
// synchronously. A new document drops the AO, and recomputes it when on.
//
// Invariant: whenever upToDate(), Document::ao() equals
// AmbientOcclusion::compute(document.tree()) and the scene shows it. The
// first mInFlight pending boxes are those the running update covers.

#include <voxtree/AmbientOcclusion.h>

#include <QElapsedTimer>
#include <QObject>
#include <QPointer>
#include <QTimer>

#include <cstddef>
#include <vector>

class QAction;
class QWidget;

namespace voxtree::editor {

class BackgroundTask;
class Document;
class VoxelScene;

class AoShading : public QObject {
    Q_OBJECT
public:
    /// `window` parents the action and the progress dialog.
    AoShading(Document& document, VoxelScene& scene, QWidget* window);
    ~AoShading() override;

    QAction* action() const { return mAction; }
    /// The AO the scene is to be drawn with: the Document's, when on and
    /// computed; else null.
    const AmbientOcclusion* shown() const;
    /// The running computation, or null.
    BackgroundTask* task() const;
    /// The running update after edits (no dialog), or null.
    BackgroundTask* updateTask() const;
    /// On, computed, and no edit waiting for its update.
    bool upToDate() const;

    /// After the scene drew an edit (MainWindow::voxelsChanged).
    void voxelsChanged(const std::vector<Index3>& voxels);
    /// After the scene was rebuilt for a new document: a project holding AO
    /// is shown with it; without, AO is computed when shading is on.
    void documentReplaced();

    /// Brings the AO up to date now, on this thread, for every edit not
    /// yet in it (a running update is dropped): before a save, the saved
    /// AO must match the voxels.
    void flush();

signals:
    /// A message for the status bar.
    void message(const QString& text);
    /// The scene now shows the AO (or, after off, plain shading).
    void shadingChanged();

private:
    void toggled(bool on);
    void startCompute();
    void startUpdate();
    void dropUpdate();
    void turnOff(const QString& why);

    Document& mDocument;
    VoxelScene& mScene;
    QWidget* mWindow;
    QAction* mAction;
    QPointer<BackgroundTask> mTask;
    std::vector<Box> mPending; ///< edits the Document's AO (or the running job) has not seen
    QPointer<BackgroundTask> mUpdate;
    std::size_t mInFlight = 0; ///< pending boxes the running update covers (the first ones)
    QElapsedTimer mUpdateClock;
    QTimer mUpdatePoll; ///< while an update runs: its progress in the status bar
    QTimer mFlushTimer;
    int mJob = 0; ///< bumped by every start, off and new document: a task's result counts only for its own job
};

} // namespace voxtree::editor
