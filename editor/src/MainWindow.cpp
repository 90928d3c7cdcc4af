#include "MainWindow.h"

#include "AoShading.h"
#include "LevelOverlay.h"
#include "OctreePanel.h"
#include "SampleScene.h"
#include "Tool.h"
#include "ToolController.h"
#include "Tools.h"
#include "VoxelScene.h"
#include "VtkView.h"

#include <voxtree/Error.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QToolBar>

#include <limits>

namespace voxtree::editor {

namespace {

/// The scene File > New starts from: 128^3 voxels of 5 cm, the floor at
/// y = 0, centred on the world origin in x and z (like the sample scene).
Project newProject()
{
    Project p;
    p.grid = VoxelGrid(7, GridFrame(0.05, {-64, 0, -64}));
    return p;
}

std::filesystem::path toPath(const QString& path)
{
    return std::filesystem::path(QFile::encodeName(QDir::toNativeSeparators(path)).toStdString());
}

QString nativePath(const QString& path)
{
    return QDir::toNativeSeparators(path);
}

QString formatBytes(double bytes)
{
    return QLocale().formattedDataSize(qint64(bytes), 1, QLocale::DataSizeTraditionalFormat);
}

QString triple(double x, double y, double z, int decimals)
{
    return QStringLiteral("%1, %2, %3").arg(x, 0, 'f', decimals).arg(y, 0, 'f', decimals).arg(z, 0, 'f', decimals);
}

} // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), mView(new VtkView(this)), mScene(std::make_unique<VoxelScene>(*mView)), mTools(makeTools()),
      mToolController(new ToolController(mDocument, mUndoStack, *mView, this)), mOctreePanel(new OctreePanel(this)),
      mOverlay(std::make_unique<LevelOverlay>(*mView)), mAoShading(new AoShading(mDocument, *mScene, this))
{
    setObjectName(QStringLiteral("mainWindow"));
    mView->setObjectName(QStringLiteral("view"));
    setCentralWidget(mView);
    addDockWidget(Qt::RightDockWidgetArea, mOctreePanel);

    mRefreshTimer.setSingleShot(true);
    mRefreshTimer.setInterval(0);
    connect(&mRefreshTimer, &QTimer::timeout, this, &MainWindow::refreshStatistics);

    connect(&mDocument, &Document::replaced, this, &MainWindow::documentReplaced);
    connect(&mDocument, &Document::voxelsChanged, this, &MainWindow::voxelsChanged);
    connect(&mDocument, &Document::filePathChanged, this, &MainWindow::updateTitle);
    connect(&mDocument, &Document::editFailed, this,
            [this](const QString& reason) { reportError(tr("Edit failed"), reason); });
    connect(&mUndoStack, &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
    connect(mView, &VtkView::hovered, this, &MainWindow::showHover);

    mOverlayTimer.setSingleShot(true);
    mOverlayTimer.setInterval(0);
    connect(&mOverlayTimer, &QTimer::timeout, this, &MainWindow::refreshOverlay);
    connect(mOctreePanel, &OctreePanel::overlayToggled, this, &MainWindow::setOverlayLevel);
    connect(mAoShading, &AoShading::message, this,
            [this](const QString& text) { statusBar()->showMessage(text, 5000); });

    createActions();
    createMenus();
    createStatusBar();
    resize(1100, 760);

    mDocument.replace(newProject(), QString(), QStringLiteral("untitled.vxt"));
}

MainWindow::~MainWindow() = default;

// ----------------------------------------------------------------- actions

void MainWindow::createActions()
{
    // Every action of the window, in one place. Shortcuts are the platform's
    // standard ones where Qt has one.
    auto make = [this](const char* name, const QString& text, const QKeySequence& key, const QString& tip,
                       const QString& icon = {}) {
        auto* a = new QAction(text, this);
        a->setObjectName(QLatin1String(name));
        if (!key.isEmpty())
            a->setShortcut(key);
        a->setStatusTip(tip);
        if (!icon.isEmpty())
            a->setIcon(QIcon::fromTheme(icon));
        return a;
    };
    QAction* a = make("actionNew", tr("&New"), QKeySequence::New, tr("Start an empty scene"), "document-new");
    connect(a, &QAction::triggered, this, &MainWindow::newDocument);
    a = make("actionOpen", tr("&Open..."), QKeySequence::Open, tr("Open a Voxtree project"), "document-open");
    connect(a, &QAction::triggered, this, &MainWindow::openWithDialog);
    a = make("actionSave", tr("&Save"), QKeySequence::Save, tr("Save the project"), "document-save");
    connect(a, &QAction::triggered, this, &MainWindow::save);
    a = make("actionSaveAs", tr("Save &As..."), QKeySequence::SaveAs, tr("Save the project under a new name"),
             "document-save-as");
    connect(a, &QAction::triggered, this, &MainWindow::saveAs);
    a = make("actionQuit", tr("&Quit"), QKeySequence::Quit, tr("Quit the editor"), "application-exit");
    connect(a, &QAction::triggered, this, &MainWindow::close);

    QAction* undo = mUndoStack.createUndoAction(this, tr("&Undo"));
    undo->setObjectName(QStringLiteral("actionUndo"));
    undo->setShortcut(QKeySequence::Undo);
    undo->setIcon(QIcon::fromTheme(QStringLiteral("edit-undo")));
    QAction* redo = mUndoStack.createRedoAction(this, tr("&Redo"));
    redo->setObjectName(QStringLiteral("actionRedo"));
    redo->setShortcut(QKeySequence::Redo);
    redo->setIcon(QIcon::fromTheme(QStringLiteral("edit-redo")));

    a = make("actionResetCamera", tr("&Reset Camera"), QKeySequence(Qt::Key_Home), tr("Look at the whole scene"),
             "zoom-fit-best");
    connect(a, &QAction::triggered, this, &MainWindow::resetCamera);

    mToolGroup = new QActionGroup(this);
    mToolGroup->setExclusive(true);
    for (const std::unique_ptr<Tool>& tool : mTools) {
        QString id = tool->name();
        id.remove(QLatin1Char('&'));
        a = make(("tool" + id).toLatin1().constData(), tool->name(), tool->shortcut(), tool->statusTip());
        a->setCheckable(true);
        mToolGroup->addAction(a);
        Tool* t = tool.get();
        connect(a, &QAction::triggered, this, [this, t] { mToolController->setTool(t); });
    }
    if (!mTools.empty()) {
        mToolGroup->actions().front()->setChecked(true);
        mToolController->setTool(mTools.front().get());
    }

    a = make("actionControls", tr("&Mouse and Keys"), QKeySequence::HelpContents, tr("The mouse bindings"));
    connect(a, &QAction::triggered, this, &MainWindow::showControls);
    a = make("actionAbout", tr("&About Voxtree"), {}, tr("About the editor"));
    connect(a, &QAction::triggered, this, &MainWindow::showAbout);
}

void MainWindow::createMenus()
{
    auto act = [this](const char* name) { return findChild<QAction*>(QLatin1String(name)); };

    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(act("actionNew"));
    file->addAction(act("actionOpen"));
    file->addAction(act("actionSave"));
    file->addAction(act("actionSaveAs"));
    file->addSeparator();
    file->addAction(act("actionQuit"));

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    edit->addAction(act("actionUndo"));
    edit->addAction(act("actionRedo"));

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(act("actionResetCamera"));
    view->addSeparator();
    mOverlayMenu = view->addMenu(tr("Level &Overlay"));
    mOverlayMenu->setObjectName(QStringLiteral("menuLevelOverlay"));
    view->addAction(mAoShading->action());
    view->addSeparator();
    QAction* panel = mOctreePanel->toggleViewAction();
    panel->setObjectName(QStringLiteral("actionShowOctreePanel"));
    view->addAction(panel);

    QMenu* tools = menuBar()->addMenu(tr("&Tools"));
    tools->addActions(mToolGroup->actions());

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(act("actionControls"));
    help->addAction(act("actionAbout"));

    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName(QStringLiteral("mainToolBar"));
    bar->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    bar->addAction(act("actionNew"));
    bar->addAction(act("actionOpen"));
    bar->addAction(act("actionSave"));
    bar->addSeparator();
    bar->addAction(act("actionUndo"));
    bar->addAction(act("actionRedo"));
    bar->addSeparator();
    bar->addActions(mToolGroup->actions());
    bar->addSeparator();
    bar->addAction(act("actionResetCamera"));
}

void MainWindow::createStatusBar()
{
    mHoverLabel = new QLabel(this);
    mHoverLabel->setObjectName(QStringLiteral("hoverLabel"));
    mCountLabel = new QLabel(this);
    mCountLabel->setObjectName(QStringLiteral("countLabel"));
    mMemoryLabel = new QLabel(this);
    mMemoryLabel->setObjectName(QStringLiteral("memoryLabel"));
    statusBar()->addWidget(mHoverLabel, 1);
    statusBar()->addPermanentWidget(mCountLabel);
    statusBar()->addPermanentWidget(mMemoryLabel);
}

// ---------------------------------------------------------------- files

void MainWindow::start(const QStringList& files)
{
    if (!files.isEmpty()) {
        load(files.front(), false);
        return;
    }
    const QString sample = sampleScenePath();
    if (sample.isEmpty()) {
        statusBar()->showMessage(tr("The bundled sample scene was not found; starting with an empty scene."));
        return;
    }
    load(sample, true);
}

void MainWindow::newDocument()
{
    if (!maybeSave())
        return;
    mUndoStack.clear();
    mDocument.replace(newProject(), QString(), QStringLiteral("untitled.vxt"));
}

void MainWindow::openWithDialog()
{
    if (!maybeSave())
        return;
    QFileDialog dialog(this, tr("Open Project"), QFileInfo(mDocument.filePath()).absolutePath(),
                       tr("Voxtree projects (*.vxt);;All files (*)"));
    dialog.setObjectName(QStringLiteral("openDialog"));
    dialog.setAcceptMode(QFileDialog::AcceptOpen);
    dialog.setFileMode(QFileDialog::ExistingFile);
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty())
        return;
    load(dialog.selectedFiles().front(), false);
}

bool MainWindow::openFile(const QString& path)
{
    if (!maybeSave())
        return false;
    return load(path, false);
}

bool MainWindow::load(const QString& path, bool asSample)
{
    Project project;
    try {
        project = ProjectFile::load(toPath(path));
    } catch (const std::exception& e) { // voxtree::Error, or std::bad_alloc for a file too big for memory
        reportError(tr("Open Failed"), tr("Could not open %1:\n%2").arg(nativePath(path), QString::fromUtf8(e.what())));
        return false;
    }
    mUndoStack.clear();
    const QString name = QFileInfo(path).fileName();
    // The bundled sample is a template: Save asks where to put the copy.
    mDocument.replace(std::move(project), asSample ? QString() : QFileInfo(path).absoluteFilePath(), name);
    statusBar()->showMessage(tr("Opened %1").arg(nativePath(path)), 4000);
    return true;
}

bool MainWindow::save()
{
    if (mDocument.filePath().isEmpty())
        return saveAs();
    return saveTo(mDocument.filePath());
}

bool MainWindow::saveAs()
{
    QString dir = QFileInfo(mDocument.filePath()).absolutePath();
    if (mDocument.filePath().isEmpty())
        dir = QDir::homePath();
    QFileDialog dialog(this, tr("Save Project As"), QDir(dir).filePath(mDocument.displayName()),
                       tr("Voxtree projects (*.vxt)"));
    dialog.setObjectName(QStringLiteral("saveDialog"));
    dialog.setAcceptMode(QFileDialog::AcceptSave);
    dialog.setDefaultSuffix(QStringLiteral("vxt"));
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty())
        return false;
    return saveTo(dialog.selectedFiles().front());
}

bool MainWindow::saveTo(const QString& path)
{
    try {
        ProjectFile::save(toPath(path), mDocument.project());
    } catch (const std::exception& e) {
        reportError(tr("Save Failed"), tr("Could not save %1:\n%2").arg(nativePath(path), QString::fromUtf8(e.what())));
        return false;
    }
    mDocument.setFilePath(QFileInfo(path).absoluteFilePath());
    mUndoStack.setClean();
    statusBar()->showMessage(tr("Saved %1").arg(nativePath(path)), 4000);
    return true;
}

bool MainWindow::maybeSave()
{
    if (mUndoStack.isClean())
        return true;
    QMessageBox box(QMessageBox::Warning, tr("Unsaved Changes"),
                    tr("%1 has unsaved changes. Save them first?").arg(mDocument.displayName()),
                    QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
    box.setObjectName(QStringLiteral("saveChangesBox"));
    box.setDefaultButton(QMessageBox::Save);
    switch (box.exec()) {
    case QMessageBox::Save:
        return save();
    case QMessageBox::Discard:
        return true;
    default:
        return false;
    }
}

void MainWindow::closeEvent(QCloseEvent* event)
{
    if (maybeSave())
        event->accept();
    else
        event->ignore();
}

void MainWindow::reportError(const QString& title, const QString& message)
{
    emit errorReported(title, message);
    auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
    box->setObjectName(QStringLiteral("errorBox"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
}

void MainWindow::showControls()
{
    auto* box = new QMessageBox(QMessageBox::Information, tr("Mouse and Keys"),
                                tr("<table>"
                                   "<tr><td>Left button</td><td>the active tool (Paint: add a voxel on the face "
                                   "clicked; Erase: remove the voxel clicked); drag for a stroke</td></tr>"
                                   "<tr><td>Right drag</td><td>orbit around the focal point</td></tr>"
                                   "<tr><td>Middle drag, Shift + right drag</td><td>pan</td></tr>"
                                   "<tr><td>Wheel</td><td>zoom</td></tr>"
                                   "<tr><td>Home</td><td>reset the camera</td></tr>"
                                   "<tr><td>B, E</td><td>Paint, Erase</td></tr>"
                                   "</table>"),
                                QMessageBox::Ok, this);
    box->setObjectName(QStringLiteral("controlsBox"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
}

void MainWindow::showAbout()
{
    QMessageBox::about(this, tr("About Voxtree"),
                       tr("Voxtree Editor %1: a sparse voxel octree editor.").arg(QApplication::applicationVersion()));
}

// ------------------------------------------------------- document -> views

void MainWindow::documentReplaced()
{
    mScene->rebuildAll(mDocument.grid(), mAoShading->shown());
    mAoShading->documentReplaced();
    rebuildOverlayMenu();
    refreshOverlay();
    resetCamera();
    updateTitle();
    scheduleRefresh();
}

void MainWindow::voxelsChanged(const std::vector<Index3>& voxels)
{
    mScene->update(mDocument.grid(), voxels, mAoShading->shown());
    mAoShading->voxelsChanged(voxels);
    mOverlayTimer.start();
    scheduleRefresh();
}

// ----------------------------------------------------------- level overlay

bool MainWindow::setOverlayLevel(int level, bool shown)
{
    bool ok = false;
    if (shown) {
        ok = mOverlay->show(mDocument.grid(), level);
        if (!ok) {
            const Octree& tree = mDocument.tree();
            if (level < 0 || level > tree.levels())
                statusBar()->showMessage(tr("The octree has no level %1.").arg(level));
            else
                statusBar()->showMessage(
                    tr("Level %1 not shown: its %L2 nodes are more than the overlay's limit of %L3 boxes.")
                        .arg(level)
                        .arg(qulonglong(tree.nodesPerLevel()[std::size_t(level)]))
                        .arg(qulonglong(LevelOverlay::kMaxBoxes)));
        }
    } else {
        mOverlay->hide(level);
    }
    syncOverlayControls();
    return ok;
}

void MainWindow::rebuildOverlayMenu()
{
    const QList<QAction*> old = mOverlayMenu->actions();
    mOverlayMenu->clear();
    qDeleteAll(old);
    for (int level = mDocument.grid().levels(); level >= 0; --level) { // root first, like the Octree panel
        auto* a = new QAction(
            tr("Level %1 (%2 voxels)").arg(level).arg(QString::number(nodeSize(level)) + QStringLiteral("³")), this);
        a->setObjectName(QStringLiteral("actionOverlayLevel%1").arg(level));
        a->setCheckable(true);
        a->setData(level);
        a->setStatusTip(tr("Draw the boxes of the octree's level-%1 nodes").arg(level));
        connect(a, &QAction::triggered, this, [this, level](bool checked) { setOverlayLevel(level, checked); });
        mOverlayMenu->addAction(a);
    }
}

void MainWindow::refreshOverlay()
{
    const std::vector<int> dropped = mOverlay->refresh(mDocument.grid());
    if (!dropped.empty())
        statusBar()->showMessage(tr("Level overlay: level %1 hidden (no such level now, or more than %L2 nodes).")
                                     .arg(dropped.front())
                                     .arg(qulonglong(LevelOverlay::kMaxBoxes)));
    syncOverlayControls();
}

void MainWindow::syncOverlayControls()
{
    for (QAction* a : mOverlayMenu->actions())
        a->setChecked(mOverlay->isShown(a->data().toInt()));
    for (int level = 0; level <= kMaxLevels; ++level)
        mOctreePanel->setOverlayShown(level, mOverlay->isShown(level));
}

void MainWindow::scheduleRefresh()
{
    mRefreshTimer.start(); // coalesces a drag's edits into one refresh
}

void MainWindow::refreshStatistics()
{
    const Octree& tree = mDocument.tree();
    mOctreePanel->refresh(tree, mDocument.grid().frame().voxelSize());
    mCountLabel->setText(tr("%L1 solid voxels").arg(qulonglong(tree.solidVoxelCount())));
    mMemoryLabel->setText(tr("octree %1 · %L2 faces in %L3 chunks")
                              .arg(formatBytes(double(tree.bytes())))
                              .arg(qulonglong(mScene->faceCount()))
                              .arg(qulonglong(mScene->chunkCount())));
    emit statisticsRefreshed();
}

void MainWindow::updateTitle()
{
    setWindowTitle(tr("%1[*] - Voxtree Editor").arg(mDocument.displayName()));
    setWindowModified(!mUndoStack.isClean());
}

void MainWindow::resetCamera()
{
    const Octree& tree = mDocument.tree();
    Box box;
    if (tree.empty()) {
        box = tree.bounds();
    } else {
        constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
        box = {{kMax, kMax, kMax}, {-1, -1, -1}};
        tree.forEachLeaf([&](const Octree::Node& n) {
            box.min = {std::min(box.min.x, n.bounds.min.x), std::min(box.min.y, n.bounds.min.y),
                       std::min(box.min.z, n.bounds.min.z)};
            box.max = {std::max(box.max.x, n.bounds.max.x), std::max(box.max.y, n.bounds.max.y),
                       std::max(box.max.z, n.bounds.max.z)};
        });
    }
    const GridFrame& frame = mDocument.grid().frame();
    mView->frameBox(frame.voxelMin(box.min), frame.voxelMin(box.max + Index3{1, 1, 1}));
}

void MainWindow::showHover(QPointF pos)
{
    const std::optional<Pick> pick = mToolController->pickAt(pos);
    if (!pick) {
        mHoverLabel->clear();
        return;
    }
    const GridFrame& frame = mDocument.grid().frame();
    const Index3 v = pick->voxel;
    const glm::dvec3 c = frame.voxelCentre(v);
    const Index3 g = frame.toGlobal(v);
    const QString where = pick->onFloor ? tr("Floor at voxel") : tr("Voxel");
    // The node path: the child index (voxtree/Coord.h) taken at each level
    // from the root down to the voxel.
    QString path;
    for (int level = mDocument.grid().levels() - 1; level >= 0; --level)
        path += QString::number(childIndex(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z), level));
    mHoverLabel->setText(tr("%1 %2 (global %3) · centre %4 m · path %5")
                             .arg(where, triple(double(v.x), double(v.y), double(v.z), 0),
                                  triple(double(g.x), double(g.y), double(g.z), 0), triple(c.x, c.y, c.z, 3), path));
}

} // namespace voxtree::editor
