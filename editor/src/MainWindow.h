#pragma once
// The editor's main window: owns the document, the undo stack (one per
// window, every edit is a command on it), the 3D view and its voxel scene,
// the tools and the Octree panel. Menus and the toolbar are built in one
// place (createActions / createMenus); every action has an objectName so
// that tests can trigger exactly what a user triggers.
//
// Dialogs: errors are shown in a window-modal QMessageBox (objectName
// "errorBox") opened without blocking, after errorReported() is emitted;
// "save changes?" (objectName "saveChangesBox") and the file dialogs
// ("openDialog", "saveDialog", "importDialog") and the VoxelizeDialog are
// modal and block until answered.
//
// Long jobs (open, save, reading and voxelizing a mesh) run in a
// BackgroundTask; openFile, saveTo and importFile wait for it in a local
// event loop, so the window keeps painting and the progress dialog's Cancel
// works, and they still return whether it succeeded. One job at a time:
// while one runs, the file actions do nothing and closing is refused.

#include "Document.h"
#include "RecentFiles.h"

#include <QMainWindow>
#include <QStringList>
#include <QTimer>
#include <QUndoStack>

#include <functional>
#include <memory>
#include <vector>

class QActionGroup;
class QLabel;
class QSpinBox;
class QMenu;

namespace voxtree::editor {

class BackgroundTask;
class AoShading;
class LevelOverlay;
class OctreePanel;
class SourceMeshLayer;
class Tool;
class ToolController;
class VoxelScene;
class VtkView;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// What `voxtree-editor [FILE]` does once the window is shown: opens the
    /// first of `files`, or the bundled sample scene when there is none.
    void start(const QStringList& files);

    /// File > Open without the file dialog: asks to save unsaved changes,
    /// then loads `path`. On failure shows the error and keeps the current
    /// document as it was. False when cancelled or failed.
    bool openFile(const QString& path);
    /// Saves the document to `path` (atomically) and makes it the
    /// document's file. On failure shows the error; the previous file at
    /// `path` and the document are unchanged.
    bool saveTo(const QString& path);
    /// File > Import Mesh without the file dialog: reads the mesh off the
    /// GUI thread, asks the VoxelizeDialog, voxelizes off the GUI thread and
    /// pushes one ImportCommand. On a bad file shows the error naming it;
    /// on any failure or Cancel the scene and undo stack are unchanged.
    bool importFile(const QString& path);
    /// True for a file name whose extension MeshImporter reads.
    static bool isMeshFile(const QString& path);

    RecentFiles& recentFiles() { return mRecentFiles; }
    SourceMeshLayer& sourceMeshLayer() { return *mSourceMeshLayer; }

    Document& document() { return mDocument; }
    QUndoStack& undoStack() { return mUndoStack; }
    VtkView& view() { return *mView; }
    VoxelScene& scene() { return *mScene; }
    ToolController& toolController() { return *mToolController; }
    OctreePanel& octreePanel() { return *mOctreePanel; }
    LevelOverlay& levelOverlay() { return *mOverlay; }
    AoShading& aoShading() { return *mAoShading; }

    /// Shows or hides `level`'s boxes in the level overlay, as View > Level
    /// Overlay > Level N (objectName "actionOverlayLevel<N>") and the
    /// Octree panel's Level cell do; both are kept in step. A level with
    /// more than LevelOverlay::kMaxBoxes nodes is refused with a status bar
    /// message. Returns whether the level is shown.
    bool setOverlayLevel(int level, bool shown);

    /// Points the camera at the solid voxels (the whole grid when empty).
    void resetCamera();

signals:
    /// Emitted before an error is shown to the user.
    void errorReported(const QString& title, const QString& message);
    /// Emitted after the status bar and the Octree panel caught up with an
    /// edit or a new document.
    void statisticsRefreshed();
    /// Emitted right after a background job started (tests cancel it here).
    void taskStarted(voxtree::editor::BackgroundTask* task);

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    void createActions();
    void createMenus();
    void createStatusBar();
    void createBrushActions();

    struct TaskOutcome {
        bool succeeded = false;
        bool cancelled = false;
        QString reason;
    };
    /// Runs `work` in a BackgroundTask and waits (local event loop) for it.
    TaskOutcome runTask(const QString& label, std::function<void(const ProgressFn&)> work);
    /// Tools and undo/redo on or off (off while runTask's job runs).
    void setEditingEnabled(bool enabled);

    void newDocument();
    void openWithDialog();
    void importWithDialog();
    /// A .vxt is opened, a mesh file imported.
    bool openAny(const QString& path);
    void rebuildRecentMenu();
    void openRecent(const QString& path);
    void showSourceMesh(bool show);
    void sourceMeshChanged();
    bool save();
    bool saveAs();
    /// True when the document may be replaced (saved, discarded or clean).
    bool maybeSave();
    bool load(const QString& path, bool asSample);
    void reportError(const QString& title, const QString& message);
    void showControls();
    void showAbout();

    void documentReplaced();
    void voxelsChanged(const std::vector<Index3>& voxels);
    void scheduleRefresh();
    void refreshStatistics();
    void updateTitle();
    void showHover(QPointF pos);
    void rebuildOverlayMenu();
    void refreshOverlay();
    void syncOverlayControls();

    Document mDocument;
    QUndoStack mUndoStack;
    VtkView* mView;
    std::unique_ptr<VoxelScene> mScene;
    std::vector<std::unique_ptr<Tool>> mTools;
    ToolController* mToolController;
    OctreePanel* mOctreePanel;
    QTimer mRefreshTimer;
    std::unique_ptr<SourceMeshLayer> mSourceMeshLayer;
    RecentFiles mRecentFiles;
    BackgroundTask* mTask = nullptr; ///< the job running, if any
    std::unique_ptr<LevelOverlay> mOverlay;
    AoShading* mAoShading;
    QMenu* mOverlayMenu = nullptr;
    QTimer mOverlayTimer; ///< coalesces a burst of edits into one overlay rebuild

    QActionGroup* mToolGroup = nullptr;
    QActionGroup* mBrushShapeGroup = nullptr;
    QSpinBox* mBrushRadius = nullptr; ///< toolbar control, objectName "brushRadiusSpin"
    QLabel* mHoverLabel = nullptr;
    QLabel* mCountLabel = nullptr;
    QLabel* mMemoryLabel = nullptr;
    QMenu* mRecentMenu = nullptr;
    QAction* mShowSourceMesh = nullptr;
};

} // namespace voxtree::editor
