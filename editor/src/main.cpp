// voxtree-editor [FILE]: opens FILE (a .vxt project; a mesh file goes
// through Import Mesh), or the bundled sample scene.
#include "MainWindow.h"
#include "VtkView.h"

#include <voxtree/MeshImporter.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>

int main(int argc, char** argv)
{
    // VTK's format must be the default before the application exists.
    QSurfaceFormat::setDefaultFormat(voxtree::editor::VtkView::defaultFormat());
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("Voxtree"));
    QApplication::setApplicationName(QStringLiteral("voxtree-editor"));
    QApplication::setApplicationDisplayName(QStringLiteral("Voxtree Editor"));
    QApplication::setApplicationVersion(QStringLiteral(VOXTREE_VERSION));

    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral("Voxtree sparse voxel octree editor."));
    parser.addHelpOption();
    parser.addVersionOption();
    QStringList meshes;
    for (const std::string& e : voxtree::MeshImporter::extensions())
        meshes << QString::fromStdString(e);
    parser.addPositionalArgument(
        QStringLiteral("file"),
        QStringLiteral("A .vxt project to open, or a mesh file (%1) to voxelize: the voxelize dialog asks for the "
                       "voxel size and mode (default: the bundled sample scene).")
            .arg(meshes.join(QStringLiteral(", "))),
        QStringLiteral("[FILE]"));
    parser.process(app);
    const QStringList files = parser.positionalArguments();
    if (files.size() > 1) {
        qCritical("voxtree-editor: give at most one file (got %lld)", static_cast<long long>(files.size()));
        return 2;
    }

    voxtree::editor::MainWindow window;
    window.show();
    window.start(files);
    return app.exec();
}
