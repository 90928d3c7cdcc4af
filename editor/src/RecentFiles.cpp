#include "RecentFiles.h"

#include <QFileInfo>
#include <QSettings>

namespace voxtree::editor {

namespace {

QString normalized(const QString& path)
{
    return QFileInfo(path).absoluteFilePath();
}

} // namespace

RecentFiles::RecentFiles(QObject* parent, QString settingsKey) : QObject(parent), mKey(std::move(settingsKey)) {}

QStringList RecentFiles::files() const
{
    // What another process or an older version wrote may be anything: clean it.
    const QStringList stored = QSettings().value(mKey).toStringList();
    QStringList files;
    for (const QString& f : stored)
        if (!f.isEmpty() && !files.contains(f) && files.size() < kMaxFiles)
            files.append(f);
    return files;
}

void RecentFiles::add(const QString& path)
{
    const QString p = normalized(path);
    QStringList list = files();
    list.removeAll(p);
    list.prepend(p);
    while (list.size() > kMaxFiles)
        list.removeLast();
    store(list);
}

void RecentFiles::remove(const QString& path)
{
    QStringList list = files();
    if (list.removeAll(path) + list.removeAll(normalized(path)) == 0)
        return;
    store(list);
}

void RecentFiles::clear()
{
    store({});
}

void RecentFiles::store(const QStringList& files)
{
    QSettings settings;
    settings.setValue(mKey, files);
    settings.sync();
    emit changed();
}

} // namespace voxtree::editor
