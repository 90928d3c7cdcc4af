// Tests for voxtree/AtomicFile.h: a failed or cancelled write never damages
// the previous file and leaves no temporary behind.
#include <voxtree/AtomicFile.h>
#include <voxtree/Error.h>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <csignal>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

using namespace voxtree;

namespace {
std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed)
{
    std::vector<std::uint8_t> v(n);
    for (std::size_t i = 0; i < n; ++i)
        v[i] = std::uint8_t(i * 7 + seed);
    return v;
}
QByteArray readAll(const QString& path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}
} // namespace

class TestAtomicFile : public QObject {
    Q_OBJECT

private slots:
    void writesAndReplaces()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("a.bin");
        AtomicFile::write(path.toStdString(), pattern(1000, 1));
        QCOMPARE(readAll(path).size(), 1000);
        AtomicFile::write(path.toStdString(), pattern(20 << 20, 2)); // several chunks
        const QByteArray b = readAll(path);
        QCOMPARE(b.size(), 20 << 20);
        QCOMPARE(std::uint8_t(b[12345]), std::uint8_t(12345 * 7 + 2));
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 1);
    }

    void keepsPermissions()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("p.bin");
        AtomicFile::write(path.toStdString(), pattern(10, 1));
        ::chmod(path.toLocal8Bit().constData(), 0640);
        AtomicFile::write(path.toStdString(), pattern(10, 2));
        struct stat st {};
        QCOMPARE(::stat(path.toLocal8Bit().constData(), &st), 0);
        QCOMPARE(int(st.st_mode & 0777), 0640);
    }

    void cancelLeavesThePreviousFile()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("c.bin");
        AtomicFile::write(path.toStdString(), pattern(100, 1));
        const QByteArray before = readAll(path);
        int calls = 0;
        try {
            AtomicFile::write(path.toStdString(), pattern(30 << 20, 9), [&](double) { return ++calls < 2; });
            QFAIL("a cancelled write did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Cancelled);
        }
        QCOMPARE(readAll(path), before);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 1);
    }

    void unwritableDirectoryIsAClearError()
    {
        QTemporaryDir dir;
        const QString missing = dir.filePath("no/such/dir/x.bin");
        try {
            AtomicFile::write(missing.toStdString(), pattern(10, 1));
            QFAIL("writing into a missing directory did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Io);
            QVERIFY(QString(e.what()).contains("x.bin"));
        }
        if (::geteuid() == 0)
            QSKIP("running as root: directory permissions are not enforced");
        const QString path = dir.filePath("ro.bin");
        AtomicFile::write(path.toStdString(), pattern(10, 1));
        ::chmod(dir.path().toLocal8Bit().constData(), 0500);
        QVERIFY_THROWS_EXCEPTION(Error, AtomicFile::write(path.toStdString(), pattern(10, 2)));
        ::chmod(dir.path().toLocal8Bit().constData(), 0700);
        QCOMPARE(readAll(path).size(), 10);
    }

    // A disk that fills up mid-write: a file size limit makes write() fail
    // with EFBIG after 1 MiB, like ENOSPC would.
    void writeFailureLeavesThePreviousFile()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("big.bin");
        AtomicFile::write(path.toStdString(), pattern(100, 1));
        const QByteArray before = readAll(path);
        struct rlimit old {};
        QCOMPARE(::getrlimit(RLIMIT_FSIZE, &old), 0);
        const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
        struct rlimit small = old;
        small.rlim_cur = 1 << 20;
        QCOMPARE(::setrlimit(RLIMIT_FSIZE, &small), 0);
        bool threw = false;
        try {
            AtomicFile::write(path.toStdString(), pattern(5 << 20, 3));
        } catch (const Error& e) {
            threw = e.kind() == Error::Kind::Io && QString(e.what()).contains("unchanged");
        }
        ::setrlimit(RLIMIT_FSIZE, &old);
        std::signal(SIGXFSZ, oldHandler);
        QVERIFY(threw);
        QCOMPARE(readAll(path), before);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 1);
    }
};

QTEST_APPLESS_MAIN(TestAtomicFile)
#include "TestAtomicFile.moc"
