// voxtree-editor [FILE.vxt]: opens FILE, or the bundled sample scene.
#include "MainWindow.h"
#include "VtkView.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>

int main(int argc, char** argv)
{
    // VTK's format must be the default before the application exists.
    QSurfaceFormat::setDefaultFormat(voxtree::editor::VtkView::defaultFormat());
    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("voxtree-editor"));
    QApplication::setApplicationDisplayName(QStringLiteral("Voxtree Editor"));
    QApplication::setApplicationVersion(QStringLiteral(VOXTREE_VERSION));

    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral("Voxtree sparse voxel octree editor."));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(QStringLiteral("file"),
                                 QStringLiteral("A .vxt project to open (default: the bundled sample scene)."),
                                 QStringLiteral("[FILE.vxt]"));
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
