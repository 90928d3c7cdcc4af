// File > Open Recent: RecentFiles on QSettings (isolated by the test mode
// of QStandardPaths), and the window keeping it: most recent first, at most
// eight, updated by open, save and import; a missing file is dropped with a
// message; Clear Menu empties it.
#include "EditorTestSupport.h"

#include <RecentFiles.h>

#include <QAction>
#include <QFile>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTemporaryDir>

using namespace voxtree;
using namespace voxtree::editor;

class TestRecentFiles : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void init() { RecentFiles().clear(); }
    void settingsAreIsolated();
    void mostRecentFirstWithoutDuplicates();
    void keepsAtMostEight();
    void openAndSaveUpdateTheMenu();
    void triggeringAnEntryOpensIt();
    void aMissingEntryIsDroppedWithAMessage();
    void clearMenuEmptiesIt();

private:
    QString project(const QString& name)
    {
        const QString path = mDir.filePath(name);
        if (!QFile::exists(path)) {
            MainWindow window;
            window.start({});
            if (!window.saveTo(path))
                return {};
        }
        return path;
    }
    static QStringList menuPaths(MainWindow& window)
    {
        QStringList paths;
        auto* menu = window.findChild<QMenu*>(QStringLiteral("menuRecent"));
        for (QAction* a : menu->actions())
            if (a->objectName().startsWith(QStringLiteral("recentFile")))
                paths << a->data().toString();
        return paths;
    }

    QTemporaryDir mDir;
};

void TestRecentFiles::settingsAreIsolated()
{
    QVERIFY(QStandardPaths::isTestModeEnabled());
    QVERIFY2(QSettings().fileName().contains(QStringLiteral("qttest")), qPrintable(QSettings().fileName()));
}

void TestRecentFiles::mostRecentFirstWithoutDuplicates()
{
    RecentFiles recent;
    QSignalSpy changed(&recent, &RecentFiles::changed);
    recent.add(QStringLiteral("/tmp/a.vxt"));
    recent.add(QStringLiteral("/tmp/b.vxt"));
    recent.add(QStringLiteral("/tmp/a.vxt"));
    QCOMPARE(recent.files(), (QStringList{QStringLiteral("/tmp/a.vxt"), QStringLiteral("/tmp/b.vxt")}));
    QCOMPARE(changed.count(), 3);
    // Another instance (another window) sees the same list.
    QCOMPARE(RecentFiles().files(), recent.files());
    recent.remove(QStringLiteral("/tmp/a.vxt"));
    QCOMPARE(recent.files(), QStringList{QStringLiteral("/tmp/b.vxt")});
    recent.remove(QStringLiteral("/tmp/none.vxt"));
    QCOMPARE(changed.count(), 4); // nothing removed, nothing emitted
}

void TestRecentFiles::keepsAtMostEight()
{
    RecentFiles recent;
    for (int i = 0; i < 11; ++i)
        recent.add(QStringLiteral("/tmp/f%1.vxt").arg(i));
    const QStringList files = recent.files();
    QCOMPARE(files.size(), RecentFiles::kMaxFiles);
    QCOMPARE(files.front(), QStringLiteral("/tmp/f10.vxt"));
    QCOMPARE(files.back(), QStringLiteral("/tmp/f3.vxt"));
}

void TestRecentFiles::openAndSaveUpdateTheMenu()
{
    const QString a = project(QStringLiteral("a.vxt")), b = project(QStringLiteral("b.vxt"));
    QVERIFY(!a.isEmpty() && !b.isEmpty());
    RecentFiles().clear();
    MainWindow window;
    QVERIFY(menuPaths(window).isEmpty());
    QVERIFY(window.openFile(a));
    QCOMPARE(menuPaths(window), QStringList{a});
    const QString c = mDir.filePath(QStringLiteral("c.vxt"));
    QVERIFY(window.saveTo(c));
    QCOMPARE(menuPaths(window), (QStringList{c, a}));
    QVERIFY(window.openFile(b));
    QCOMPARE(menuPaths(window), (QStringList{b, c, a}));
    QCOMPARE(window.recentFiles().files(), (QStringList{b, c, a}));
    // The bundled sample is a template, not a recent file.
    window.start({});
    QCOMPARE(menuPaths(window), (QStringList{b, c, a}));
}

void TestRecentFiles::triggeringAnEntryOpensIt()
{
    const QString a = project(QStringLiteral("a.vxt"));
    MainWindow window;
    window.recentFiles().add(a);
    auto* entry = window.findChild<QAction*>(QStringLiteral("recentFile1"));
    QVERIFY(entry);
    QVERIFY(window.document().tree().empty());
    entry->trigger();
    QCOMPARE(window.document().filePath(), a);
    QVERIFY(!window.document().tree().empty());
}

void TestRecentFiles::aMissingEntryIsDroppedWithAMessage()
{
    const QString a = project(QStringLiteral("a.vxt"));
    const QString gone = mDir.filePath(QStringLiteral("gone.vxt"));
    QVERIFY(!QFile::exists(gone));
    MainWindow window;
    window.recentFiles().add(a);
    window.recentFiles().add(gone);
    const Project before = window.document().project();
    QSignalSpy errors(&window, &MainWindow::errorReported);
    auto* entry = window.findChild<QAction*>(QStringLiteral("recentFile1"));
    QCOMPARE(entry->data().toString(), gone);
    entry->trigger();
    QCOMPARE(errors.count(), 1);
    QVERIFY2(errors.front().at(1).toString().contains(QStringLiteral("gone.vxt")),
             qPrintable(errors.front().at(1).toString()));
    QMessageBox* box = nullptr;
    QVERIFY(QTest::qWaitFor([&] {
        box = window.findChild<QMessageBox*>(QStringLiteral("errorBox"));
        return box && box->isVisible();
    }));
    box->button(QMessageBox::Ok)->click();
    QCOMPARE(menuPaths(window), QStringList{a});
    QCOMPARE(window.recentFiles().files(), QStringList{a});
    QVERIFY(window.document().project() == before);
}

void TestRecentFiles::clearMenuEmptiesIt()
{
    MainWindow window;
    window.recentFiles().add(QStringLiteral("/tmp/x.vxt"));
    auto* clear = window.findChild<QAction*>(QStringLiteral("actionClearRecent"));
    QVERIFY(clear && clear->isEnabled());
    QVERIFY(window.findChild<QMenu*>(QStringLiteral("menuRecent"))->actions().contains(clear));
    clear->trigger();
    QVERIFY(menuPaths(window).isEmpty());
    QVERIFY(window.recentFiles().files().isEmpty());
    QVERIFY(!clear->isEnabled());
}

QTEST_MAIN(TestRecentFiles)
#include "TestRecentFiles.moc"
