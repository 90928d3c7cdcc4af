#pragma once
// File > Open Recent's list: absolute paths of the projects (and mesh files)
// last opened, saved or imported, most recent first, at most kMaxFiles, no
// duplicates. Kept in QSettings (the application's organization and name)
// under one key, so every window of the editor shares it and it survives a
// restart. Tests isolate it with QStandardPaths::setTestModeEnabled(true).

#include <QObject>
#include <QString>
#include <QStringList>

namespace voxtree::editor {

class RecentFiles : public QObject {
    Q_OBJECT
public:
    static constexpr int kMaxFiles = 8;

    explicit RecentFiles(QObject* parent = nullptr, QString settingsKey = QStringLiteral("recentFiles"));

    /// Most recent first; never more than kMaxFiles entries.
    QStringList files() const;
    /// Puts `path` (made absolute) first, dropping an older copy of it and
    /// whatever falls beyond kMaxFiles. Emits changed().
    void add(const QString& path);
    /// Emits changed() when `path` was in the list.
    void remove(const QString& path);
    /// Emits changed().
    void clear();

signals:
    void changed();

private:
    void store(const QStringList& files);

    QString mKey;
};

} // namespace voxtree::editor
