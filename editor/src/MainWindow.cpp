#include "MainWindow.h"

#include "AoShading.h"
#include "BackgroundTask.h"
#include "ImportCommand.h"
#include "LevelOverlay.h"
#include "OctreePanel.h"
#include "SampleScene.h"
#include "SourceMeshLayer.h"
#include "Tool.h"
#include "ToolController.h"
#include "Tools.h"
#include "VoxelScene.h"
#include "VoxelizeDialog.h"
#include "VtkView.h"

#include <voxtree/Error.h>
#include <voxtree/MeshImporter.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QEventLoop>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QStatusBar>
#include <QToolBar>

#include <algorithm>
#include <limits>
#include <memory>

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
      mSourceMeshLayer(std::make_unique<SourceMeshLayer>(*mView)), mRecentFiles(this),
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
    connect(&mDocument, &Document::sourceMeshChanged, this, &MainWindow::sourceMeshChanged);
    connect(&mRecentFiles, &RecentFiles::changed, this, &MainWindow::rebuildRecentMenu);

    mOverlayTimer.setSingleShot(true);
    mOverlayTimer.setInterval(0);
    connect(&mOverlayTimer, &QTimer::timeout, this, &MainWindow::refreshOverlay);
    connect(mOctreePanel, &OctreePanel::overlayToggled, this, &MainWindow::setOverlayLevel);
    connect(mAoShading, &AoShading::message, this,
            [this](const QString& text) { statusBar()->showMessage(text, 5000); });
    // Shaded chunks are drawn as a quad per face: the triangle count changes.
    connect(mAoShading, &AoShading::shadingChanged, this, &MainWindow::scheduleRefresh);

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
    a = make("actionImportMesh", tr("&Import Mesh..."), QKeySequence(Qt::CTRL | Qt::Key_I),
             tr("Voxelize a mesh file (OBJ, OFF, STL, PLY, OM) into the scene"), "document-import");
    connect(a, &QAction::triggered, this, &MainWindow::importWithDialog);
    a = make("actionClearRecent", tr("&Clear Menu"), {}, tr("Forget the recently used files"));
    connect(a, &QAction::triggered, &mRecentFiles, &RecentFiles::clear);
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
    mShowSourceMesh = make("actionShowSourceMesh", tr("Show &Source Mesh"), {},
                           tr("Draw the mesh the scene was voxelized from over the voxels"));
    mShowSourceMesh->setCheckable(true);
    mShowSourceMesh->setEnabled(false);
    connect(mShowSourceMesh, &QAction::toggled, this, &MainWindow::showSourceMesh);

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

    createBrushActions();

    a = make("actionControls", tr("&Mouse and Keys"), QKeySequence::HelpContents, tr("The mouse bindings"));
    connect(a, &QAction::triggered, this, &MainWindow::showControls);
    a = make("actionAbout", tr("&About Voxtree"), {}, tr("About the editor"));
    connect(a, &QAction::triggered, this, &MainWindow::showAbout);
}

void MainWindow::createBrushActions()
{
    // Brush shape (one of), radius up and down; the toolbar's spin box and
    // these actions all go through ToolController::setBrush, and follow its
    // brushChanged signal, so they never disagree.
    mBrushShapeGroup = new QActionGroup(this);
    mBrushShapeGroup->setExclusive(true);
    for (BrushShape shape : {BrushShape::Cube, BrushShape::Sphere}) {
        auto* a = new QAction(tr("%1 Brush").arg(Brush::shapeName(shape)), this);
        a->setObjectName(shape == BrushShape::Cube ? QStringLiteral("actionBrushCube")
                                                   : QStringLiteral("actionBrushSphere"));
        a->setCheckable(true);
        a->setChecked(mToolController->brush().shape == shape);
        a->setStatusTip(tr("Tools act on a %1 of voxels around the voxel clicked").arg(Brush::shapeName(shape)));
        mBrushShapeGroup->addAction(a);
        connect(a, &QAction::triggered, this, [this, shape] {
            Brush b = mToolController->brush();
            b.shape = shape;
            mToolController->setBrush(b);
        });
    }
    auto resize = [this](int delta) {
        Brush b = mToolController->brush();
        b.radius += delta;
        mToolController->setBrush(b);
    };
    auto* larger = new QAction(tr("&Larger Brush"), this);
    larger->setObjectName(QStringLiteral("actionBrushLarger"));
    larger->setShortcut(QKeySequence(Qt::Key_BracketRight));
    larger->setStatusTip(tr("Brush radius one voxel larger"));
    connect(larger, &QAction::triggered, this, [resize] { resize(+1); });
    auto* smaller = new QAction(tr("&Smaller Brush"), this);
    smaller->setObjectName(QStringLiteral("actionBrushSmaller"));
    smaller->setShortcut(QKeySequence(Qt::Key_BracketLeft));
    smaller->setStatusTip(tr("Brush radius one voxel smaller"));
    connect(smaller, &QAction::triggered, this, [resize] { resize(-1); });

    mBrushRadius = new QSpinBox(this);
    mBrushRadius->setObjectName(QStringLiteral("brushRadiusSpin"));
    mBrushRadius->setRange(0, Brush::kMaxRadius);
    mBrushRadius->setPrefix(tr("radius "));
    mBrushRadius->setSuffix(tr(" vox"));
    mBrushRadius->setToolTip(tr("Brush radius in voxels (0: one voxel)"));
    mBrushRadius->setValue(mToolController->brush().radius);
    connect(mBrushRadius, &QSpinBox::valueChanged, this, [this](int r) {
        Brush b = mToolController->brush();
        b.radius = r;
        mToolController->setBrush(b);
    });
    connect(mToolController, &ToolController::brushChanged, this, [this](const Brush& b) {
        mBrushRadius->setValue(b.radius);
        for (QAction* a : mBrushShapeGroup->actions())
            a->setChecked(a->objectName() == (b.shape == BrushShape::Cube ? QLatin1String("actionBrushCube")
                                                                          : QLatin1String("actionBrushSphere")));
        statusBar()->showMessage(tr("Brush: %1, radius %2").arg(Brush::shapeName(b.shape)).arg(b.radius), 2000);
    });
}

void MainWindow::createMenus()
{
    auto act = [this](const char* name) { return findChild<QAction*>(QLatin1String(name)); };

    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(act("actionNew"));
    file->addAction(act("actionOpen"));
    mRecentMenu = file->addMenu(tr("Open &Recent"));
    mRecentMenu->setObjectName(QStringLiteral("menuRecent"));
    connect(mRecentMenu, &QMenu::aboutToShow, this, &MainWindow::rebuildRecentMenu);
    rebuildRecentMenu();
    file->addAction(act("actionImportMesh"));
    file->addAction(act("actionSave"));
    file->addAction(act("actionSaveAs"));
    file->addSeparator();
    file->addAction(act("actionQuit"));

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    edit->addAction(act("actionUndo"));
    edit->addAction(act("actionRedo"));

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(act("actionResetCamera"));
    view->addAction(mShowSourceMesh);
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
    tools->addSeparator();
    QMenu* brush = tools->addMenu(tr("&Brush"));
    brush->setObjectName(QStringLiteral("menuBrush"));
    brush->addActions(mBrushShapeGroup->actions());
    brush->addSeparator();
    brush->addAction(act("actionBrushLarger"));
    brush->addAction(act("actionBrushSmaller"));

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(act("actionControls"));
    help->addAction(act("actionAbout"));

    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName(QStringLiteral("mainToolBar"));
    bar->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    bar->addAction(act("actionNew"));
    bar->addAction(act("actionOpen"));
    bar->addAction(act("actionImportMesh"));
    bar->addAction(act("actionSave"));
    bar->addSeparator();
    bar->addAction(act("actionUndo"));
    bar->addAction(act("actionRedo"));
    bar->addSeparator();
    bar->addActions(mToolGroup->actions());
    bar->addWidget(mBrushRadius);
    bar->addActions(mBrushShapeGroup->actions());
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
        if (isMeshFile(files.front()))
            importFile(files.front());
        else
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

void MainWindow::setEditingEnabled(bool enabled)
{
    mToolController->setEnabled(enabled);
    auto* undo = findChild<QAction*>(QStringLiteral("actionUndo"));
    auto* redo = findChild<QAction*>(QStringLiteral("actionRedo"));
    undo->setEnabled(enabled && mUndoStack.canUndo());
    redo->setEnabled(enabled && mUndoStack.canRedo());
}

MainWindow::TaskOutcome MainWindow::runTask(const QString& label, std::function<void(const ProgressFn&)> work)
{
    TaskOutcome outcome;
    bool ended = false;
    QEventLoop loop;
    BackgroundTask* task = BackgroundTask::start(
        this, label, std::move(work), [&] { outcome.succeeded = true; },
        [&](const QString& reason, bool cancelled) {
            outcome.reason = reason;
            outcome.cancelled = cancelled;
        });
    connect(task, &BackgroundTask::ended, &loop, [&] {
        ended = true;
        loop.quit();
    });
    mTask = task;
    // Until the window-modal dialog shows (BackgroundTask::kShowDelayMs),
    // the window still takes input: no edit may slip in under the job, whose
    // result is built from (and replaces) the scene as it was.
    setEditingEnabled(false);
    emit taskStarted(task);
    if (!ended)
        loop.exec(); // the window keeps painting; the dialog's Cancel works
    mTask = nullptr;
    setEditingEnabled(true);
    return outcome;
}

void MainWindow::newDocument()
{
    if (mTask || !maybeSave())
        return;
    mUndoStack.clear();
    mDocument.replace(newProject(), QString(), QStringLiteral("untitled.vxt"));
}

void MainWindow::openWithDialog()
{
    if (mTask || !maybeSave())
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
    if (mTask || !maybeSave())
        return false;
    return load(path, false);
}

bool MainWindow::openAny(const QString& path)
{
    return isMeshFile(path) ? importFile(path) : openFile(path);
}

bool MainWindow::load(const QString& path, bool asSample)
{
    if (mTask)
        return false;
    Project project;
    const std::filesystem::path file = toPath(path);
    const QString name = QFileInfo(path).fileName();
    // voxtree::Error, or std::bad_alloc for a file too big for memory
    const TaskOutcome r = runTask(tr("Opening %1...").arg(name),
                                  [&](const ProgressFn& progress) { project = ProjectFile::load(file, progress); });
    if (r.cancelled) {
        statusBar()->showMessage(tr("Opening %1 cancelled; the scene is unchanged.").arg(nativePath(path)), 6000);
        return false;
    }
    if (!r.succeeded) {
        reportError(tr("Open Failed"), tr("Could not open %1:\n%2").arg(nativePath(path), r.reason));
        return false;
    }
    mUndoStack.clear();
    // The bundled sample is a template: Save asks where to put the copy.
    mDocument.replace(std::move(project), asSample ? QString() : QFileInfo(path).absoluteFilePath(), name);
    if (!asSample)
        mRecentFiles.add(path);
    QString message = tr("Opened %1").arg(nativePath(path));
    const QStringList sources = mDocument.sourceMeshPaths();
    if (sources.size() == 1 && QFileInfo::exists(sources.front()))
        message += tr(" · voxelized from %1: View > Show Source Mesh shows it").arg(nativePath(sources.front()));
    else if (sources.size() > 1)
        message += tr(" · voxelized from %n meshes: View > Show Source Mesh shows them", nullptr, int(sources.size()));
    statusBar()->showMessage(message, 6000);
    return true;
}

bool MainWindow::isMeshFile(const QString& path)
{
    const QString suffix = QLatin1Char('.') + QFileInfo(path).suffix().toLower();
    for (const std::string& e : MeshImporter::extensions())
        if (QString::fromStdString(e) == suffix)
            return true;
    return false;
}

void MainWindow::importWithDialog()
{
    if (mTask)
        return;
    QStringList patterns;
    for (const std::string& e : MeshImporter::extensions())
        patterns << QStringLiteral("*") + QString::fromStdString(e);
    QString dir = QFileInfo(mDocument.sourceMeshPath()).absolutePath();
    if (mDocument.sourceMeshPath().isEmpty())
        dir = mDocument.filePath().isEmpty() ? QDir::homePath() : QFileInfo(mDocument.filePath()).absolutePath();
    QFileDialog dialog(this, tr("Import Mesh"), dir,
                       tr("Meshes (%1);;All files (*)").arg(patterns.join(QLatin1Char(' '))));
    dialog.setObjectName(QStringLiteral("importDialog"));
    dialog.setAcceptMode(QFileDialog::AcceptOpen);
    dialog.setFileMode(QFileDialog::ExistingFile);
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty())
        return;
    importFile(dialog.selectedFiles().front());
}

bool MainWindow::importFile(const QString& path)
{
    if (mTask)
        return false;
    const QString name = QFileInfo(path).fileName();
    const std::filesystem::path file = toPath(path);
    auto mesh = std::make_shared<TriangleMesh>();
    ImportReport report;
    TaskOutcome r = runTask(tr("Reading %1...").arg(name), [&](const ProgressFn& progress) {
        *mesh = MeshImporter::read(file, &report, glm::dmat4(1.0), progress);
    });
    if (r.cancelled) {
        statusBar()->showMessage(tr("Import of %1 cancelled; the scene is unchanged.").arg(nativePath(path)), 6000);
        return false;
    }
    if (!r.succeeded) {
        reportError(tr("Import Failed"), tr("Could not import %1:\n%2").arg(nativePath(path), r.reason));
        return false;
    }

    VoxelizeDialog settings(mesh, name, mDocument.grid(), this);
    if (settings.exec() != QDialog::Accepted)
        return false;
    const Voxelizer::Options options = settings.options();
    const bool merge = settings.merge();

    // The worker builds the complete new scene; the document is not touched
    // until it succeeded (a Cancel or failure changes nothing).
    Project scene;
    if (merge) {
        scene = mDocument.project(); // a copy: the worker never sees the document
        scene.ao.reset();            // it would not match the merged voxels
    }
    Voxelizer::Result result;
    r = runTask(tr("Voxelizing %1...").arg(name), [&](const ProgressFn& progress) {
        if (merge) {
            result = Voxelizer::voxelizeInto(scene.grid, *mesh, options, progress);
        } else {
            result = Voxelizer::voxelize(*mesh, options, progress);
            scene.grid = std::move(result.grid);
        }
    });
    if (r.cancelled) {
        statusBar()->showMessage(tr("Voxelizing %1 cancelled; the scene is unchanged.").arg(nativePath(path)), 6000);
        return false;
    }
    if (!r.succeeded) {
        reportError(tr("Import Failed"), tr("Could not voxelize %1:\n%2").arg(nativePath(path), r.reason));
        return false;
    }
    // The scene's source meshes: this one alone (Replace), or appended to
    // those the scene came from (Merge). When those are named but not read
    // yet, the combined mesh is left for Show Source Mesh to read.
    std::shared_ptr<const TriangleMesh> source = mesh;
    const int earlier = merge ? int(mDocument.sourceMeshPaths().size()) : 0;
    scene.metadata[Document::sourceMeshKey(earlier)] = QFileInfo(path).absoluteFilePath().toStdString();
    if (earlier > 0) {
        if (mDocument.sourceMesh()) {
            auto all = std::make_shared<TriangleMesh>(*mDocument.sourceMesh());
            all->append(*mesh);
            source = std::move(all);
        } else {
            source.reset();
        }
    }
    scene.metadata["source.mode"] = Voxelizer::name(options.mode);
    scene.metadata["source.voxelSize"] = QString::number(scene.grid.frame().voxelSize(), 'g', 17).toStdString();
    const QString text = merge ? tr("Merge %1").arg(name) : tr("Import %1").arg(name);
    mUndoStack.push(new ImportCommand(mDocument, std::move(scene), std::move(source), text));
    mRecentFiles.add(path);

    QStringList notes;
    if (report.degenerateTriangles > 0)
        notes << tr("%L1 degenerate triangles skipped").arg(qulonglong(report.degenerateTriangles));
    if (report.irregularPolygons > 0)
        notes << tr("%L1 self-intersecting or non-planar polygons split as well as possible")
                     .arg(qulonglong(report.irregularPolygons));
    if (!report.watertight())
        notes << tr("the mesh is not closed");
    if (options.mode == Voxelizer::Mode::Solid && result.insideMethod == Voxelizer::InsideMethod::ParityVoteXYZ)
        notes << tr("inside decided by a parity vote along x, y and z");
    QString message = tr("%1 %2: %L3 triangles in %4 s")
                          .arg(merge ? tr("Merged") : tr("Imported"), nativePath(path))
                          .arg(qulonglong(result.triangles))
                          .arg(result.seconds, 0, 'f', 2);
    if (!notes.isEmpty())
        message += QStringLiteral(" · ") + notes.join(QStringLiteral("; "));
    statusBar()->showMessage(message, 10000);
    return true;
}

void MainWindow::rebuildRecentMenu()
{
    if (!mRecentMenu)
        return;
    // Not clear(): an entry may be rebuilt away while its own triggered()
    // runs (a missing file removed from the list), so it is deleted later.
    for (QAction* old : mRecentMenu->actions()) {
        mRecentMenu->removeAction(old);
        if (old->parent() == mRecentMenu) {
            old->setObjectName(QString()); // findChild finds only the live entries
            old->deleteLater();
        }
    }
    const QStringList files = mRecentFiles.files();
    for (int i = 0; i < files.size(); ++i) {
        const QString path = files[i];
        QAction* a = mRecentMenu->addAction(tr("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()));
        a->setObjectName(QStringLiteral("recentFile%1").arg(i + 1));
        a->setData(path);
        a->setStatusTip(nativePath(path));
        connect(a, &QAction::triggered, this, [this, path] { openRecent(path); });
    }
    mRecentMenu->addSeparator();
    QAction* clear = findChild<QAction*>(QStringLiteral("actionClearRecent"));
    clear->setEnabled(!files.isEmpty());
    mRecentMenu->addAction(clear);
    mRecentMenu->setEnabled(true);
}

void MainWindow::openRecent(const QString& path)
{
    if (mTask)
        return;
    if (!QFileInfo::exists(path)) {
        mRecentFiles.remove(path);
        reportError(tr("File Not Found"),
                    tr("%1 no longer exists; it was removed from the recent files.").arg(nativePath(path)));
        return;
    }
    openAny(path);
}

void MainWindow::sourceMeshChanged()
{
    mSourceMeshLayer->setMesh(mDocument.sourceMesh());
    const QStringList paths = mDocument.sourceMeshPaths();
    const bool available = mDocument.sourceMesh() || std::any_of(paths.begin(), paths.end(),
                                                                 [](const QString& p) { return QFileInfo::exists(p); });
    mShowSourceMesh->setEnabled(available);
    if (!available)
        mShowSourceMesh->setChecked(false);
}

void MainWindow::showSourceMesh(bool show)
{
    if (show && !mDocument.sourceMesh()) {
        // A reopened project: read the meshes it names (those still there).
        const QStringList paths = mDocument.sourceMeshPaths();
        QStringList present, missing;
        for (const QString& p : paths)
            (QFileInfo::exists(p) ? present : missing) << p;
        auto mesh = std::make_shared<TriangleMesh>();
        QString failedPath;
        const TaskOutcome r =
            mTask || present.isEmpty()
                ? TaskOutcome{}
                : runTask(present.size() == 1 ? tr("Reading %1...").arg(QFileInfo(present.front()).fileName())
                                              : tr("Reading %n source meshes...", nullptr, int(present.size())),
                          [&](const ProgressFn& progress) {
                              const auto n = double(present.size());
                              for (int i = 0; i < present.size(); ++i) {
                                  failedPath = present[i];
                                  const ProgressFn part = [&](double f) {
                                      return !progress || progress((double(i) + f) / n);
                                  };
                                  mesh->append(MeshImporter::read(toPath(present[i]), nullptr, glm::dmat4(1.0), part));
                              }
                              failedPath.clear();
                          });
        if (!r.succeeded) {
            const QSignalBlocker block(mShowSourceMesh);
            mShowSourceMesh->setChecked(false);
            if (!r.cancelled && !r.reason.isEmpty())
                reportError(tr("Source Mesh"),
                            tr("Could not read the source mesh %1:\n%2").arg(nativePath(failedPath), r.reason));
            return;
        }
        if (!missing.isEmpty()) {
            QStringList names;
            for (const QString& p : missing)
                names << nativePath(p);
            statusBar()->showMessage(tr("Showing %n of the source meshes; missing: %1", nullptr, int(present.size()))
                                         .arg(names.join(QStringLiteral(", "))),
                                     8000);
        }
        mDocument.setSourceMesh(std::move(mesh));
    }
    mSourceMeshLayer->setVisible(show);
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
    if (mTask)
        return false;
    mAoShading->flush(); // an edit's AO update still pending goes in first
    // The worker writes a copy taken now (one extra octree while saving), so
    // an edit made before the progress dialog appears cannot tear the file.
    const auto snapshot = std::make_shared<const Project>(mDocument.project());
    const int index = mUndoStack.index();
    const std::filesystem::path file = toPath(path);
    const TaskOutcome r = runTask(tr("Saving %1...").arg(QFileInfo(path).fileName()),
                                  [&](const ProgressFn& progress) { ProjectFile::save(file, *snapshot, progress); });
    if (r.cancelled) {
        statusBar()->showMessage(tr("Save cancelled; %1 was not changed.").arg(nativePath(path)), 6000);
        return false;
    }
    if (!r.succeeded) {
        reportError(tr("Save Failed"), tr("Could not save %1:\n%2").arg(nativePath(path), r.reason));
        return false;
    }
    mDocument.setFilePath(QFileInfo(path).absoluteFilePath());
    if (mUndoStack.index() == index) // what was written is what is shown
        mUndoStack.setClean();
    mRecentFiles.add(path);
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
    if (mTask) { // a job is running: cancel it first, close afterwards
        mTask->cancel();
        event->ignore();
        return;
    }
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
                                   "<tr><td>Left button</td><td>the active tool (Paint: add the brush on the face "
                                   "clicked; Erase: remove the brush around the voxel clicked); drag for a "
                                   "stroke</td></tr>"
                                   "<tr><td>Right drag</td><td>orbit around the focal point</td></tr>"
                                   "<tr><td>Middle drag, Shift + right drag</td><td>pan</td></tr>"
                                   "<tr><td>Wheel</td><td>zoom</td></tr>"
                                   "<tr><td>Home</td><td>reset the camera</td></tr>"
                                   "<tr><td>B, E</td><td>Paint, Erase</td></tr>"
                                   "<tr><td>[, ]</td><td>brush radius smaller, larger</td></tr>"
                                   "<tr><td>Ctrl+I</td><td>import a mesh and voxelize it</td></tr>"
                                   "<tr><td>Ctrl+N, Ctrl+O, Ctrl+S, Ctrl+Shift+S</td><td>new, open, save, save "
                                   "as</td></tr>"
                                   "<tr><td>Ctrl+Z, Ctrl+Shift+Z</td><td>undo, redo</td></tr>"
                                   "<tr><td>View menu</td><td>level overlay (also the Octree panel's Level "
                                   "checkboxes), AO shading, source mesh</td></tr>"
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
    mMemoryLabel->setText(tr("octree %1 · %L2 faces as %L3 triangles in %L4 chunks")
                              .arg(formatBytes(double(tree.bytes())))
                              .arg(qulonglong(mScene->faceCount()))
                              .arg(qulonglong(mScene->triangleCount()))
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
