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
// ("openDialog", "saveDialog") are modal and block until answered.

#include "Document.h"

#include <QMainWindow>
#include <QStringList>
#include <QTimer>
#include <QUndoStack>

#include <memory>
#include <vector>

class QActionGroup;
class QLabel;
class QMenu;

namespace voxtree::editor {

class AoShading;
class LevelOverlay;
class OctreePanel;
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

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    void createActions();
    void createMenus();
    void createStatusBar();

    void newDocument();
    void openWithDialog();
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
    std::unique_ptr<LevelOverlay> mOverlay;
    AoShading* mAoShading;
    QMenu* mOverlayMenu = nullptr;
    QTimer mOverlayTimer; ///< coalesces a burst of edits into one overlay rebuild

    QActionGroup* mToolGroup = nullptr;
    QLabel* mHoverLabel = nullptr;
    QLabel* mCountLabel = nullptr;
    QLabel* mMemoryLabel = nullptr;
};

} // namespace voxtree::editor
