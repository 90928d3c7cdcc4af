#include "SampleScene.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QStringList>

namespace voxtree::editor {

QString sampleScenePath()
{
    const QString name = QStringLiteral("scenes/sample.vxt");
    const QString bin = QCoreApplication::applicationDirPath();
    const QStringList candidates = {
        bin + QStringLiteral("/resources/") + name,
        bin + QStringLiteral("/../resources/") + name,
        bin + QStringLiteral("/../share/voxtree/") + name,
        QStringLiteral(VOXTREE_SOURCE_DIR "/resources/") + name,
    };
    for (const QString& c : candidates)
        if (QFileInfo(c).isFile())
            return QDir::cleanPath(QFileInfo(c).absoluteFilePath());
    return {};
}

} // namespace voxtree::editor
