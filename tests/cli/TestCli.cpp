// End-to-end tests of the `voxtree` command line (core/cli). Every test runs
// the real binary through QProcess inside its own QTemporaryDir and checks
// the exit status, stdout, stderr and the files on disk against values
// worked out by hand, by brute force, or with the core library directly.
//
// The CLI's contract (core/cli/main.cpp): exit status 0 on success, 1 on a
// user error with exactly one line "voxtree: ..." on stderr; with --json a
// command prints exactly one JSON object on stdout. A user error never
// changes a file.
//
// Tests for known CLI bugs are marked with QEXPECT_FAIL and a comment that
// starts with "BUG"; they turn into XPASS failures once the bug is fixed, so
// the mark has to be removed then.
#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Coord.h>
#include <voxtree/GridFrame.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/Octree.h>
#include <voxtree/ProjectFile.h>
#include <voxtree/Voxelizer.h>

#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <QMap>
#include <QProcess>
#include <QRegularExpression>
#include <QScopeGuard>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <grp.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef VOXTREE_CLI_PATH
#error "VOXTREE_CLI_PATH must name the voxtree binary (see tests/cli/CMakeLists.txt)"
#endif
#if !defined(VOXTREE_TEST_DATA) || !defined(VOXTREE_BUNNY_OBJ)
#error "VOXTREE_TEST_DATA and VOXTREE_BUNNY_OBJ must name the test meshes (see tests/cli/CMakeLists.txt)"
#endif

using namespace voxtree;

namespace {

constexpr int kTimeoutMs = 60000;
constexpr uid_t kNobody = 65534;

// ---------------------------------------------------------------- running

struct Run {
    bool finished = false;
    QProcess::ExitStatus status = QProcess::CrashExit;
    int code = -1;
    QByteArray out;
    QByteArray err;

    QString describe() const
    {
        return QStringLiteral("finished %1, %2, exit code %3\n--- stdout:\n%4\n--- stderr:\n%5")
            .arg(finished)
            .arg(status == QProcess::NormalExit ? "normal exit" : "CRASHED")
            .arg(code)
            .arg(QString::fromUtf8(out), QString::fromUtf8(err));
    }
};

struct RunOptions {
    std::function<void()> inChild; ///< runs in the child between fork and exec
    QString stdoutFile;            ///< redirect stdout to this file
};

Run runCli(const QString& workDir, const QStringList& args, const RunOptions& options = {})
{
    QProcess p;
    p.setProgram(QStringLiteral(VOXTREE_CLI_PATH));
    p.setArguments(args);
    p.setWorkingDirectory(workDir);
    const std::function<void()> inChild = options.inChild;
    p.setChildProcessModifier([inChild] {
        const rlimit noCore{0, 0}; // a crashing CLI must not litter core files
        ::setrlimit(RLIMIT_CORE, &noCore);
        if (inChild)
            inChild();
    });
    if (!options.stdoutFile.isEmpty())
        p.setStandardOutputFile(options.stdoutFile);
    Run r;
    p.start();
    if (p.waitForStarted(kTimeoutMs) && p.waitForFinished(kTimeoutMs)) {
        r.finished = true;
    } else {
        p.kill();
        p.waitForFinished(5000);
    }
    r.status = p.exitStatus();
    r.code = p.exitCode();
    r.out = p.readAllStandardOutput();
    r.err = p.readAllStandardError();
    return r;
}

#define VERIFY_SUCCESS(r)                                                                                              \
    do {                                                                                                               \
        QVERIFY2((r).finished, qPrintable((r).describe()));                                                            \
        QVERIFY2((r).status == QProcess::NormalExit, qPrintable((r).describe()));                                      \
        QVERIFY2((r).code == 0, qPrintable((r).describe()));                                                           \
        QVERIFY2((r).err.isEmpty(), qPrintable((r).describe()));                                                       \
    } while (false)

/// A user error: exit 1 without crashing, exactly one "voxtree: " line on
/// stderr that contains `needle`, and nothing on stdout.
#define VERIFY_USER_ERROR(r, needle)                                                                                   \
    do {                                                                                                               \
        QVERIFY2((r).finished, qPrintable((r).describe()));                                                            \
        QVERIFY2((r).status == QProcess::NormalExit, qPrintable((r).describe()));                                      \
        QVERIFY2((r).code == 1, qPrintable((r).describe()));                                                           \
        QVERIFY2((r).out.isEmpty(), qPrintable((r).describe()));                                                       \
        QVERIFY2((r).err.startsWith("voxtree: "), qPrintable((r).describe()));                                         \
        QVERIFY2((r).err.endsWith('\n') && (r).err.count('\n') == 1, qPrintable((r).describe()));                      \
        QVERIFY2((r).err.contains(QByteArray(needle)),                                                                 \
                 qPrintable("expected '" + QString(needle) + "' in stderr; " + (r).describe()));                       \
    } while (false)

// ---------------------------------------------------------------- output

/// Parses stdout as exactly one JSON object on one line; sets *why on failure.
QJsonObject singleJsonObject(const QByteArray& out, QString* why)
{
    if (!out.endsWith('\n') || out.count('\n') != 1) {
        *why = "stdout is not exactly one line: " + QString::fromUtf8(out);
        return {};
    }
    QJsonParseError e;
    const QJsonDocument doc = QJsonDocument::fromJson(out, &e);
    if (e.error != QJsonParseError::NoError) {
        *why = "stdout is not JSON (" + e.errorString() + "): " + QString::fromUtf8(out);
        return {};
    }
    if (!doc.isObject()) {
        *why = "stdout is JSON but not an object: " + QString::fromUtf8(out);
        return {};
    }
    why->clear();
    return doc.object();
}

#define PARSE_JSON(var, out)                                                                                           \
    QJsonObject var;                                                                                                   \
    do {                                                                                                               \
        QString why_;                                                                                                  \
        var = singleJsonObject((out), &why_);                                                                          \
        QVERIFY2(why_.isEmpty(), qPrintable(why_));                                                                    \
    } while (false)

/// The exact unsigned integer after "key": in raw JSON (QJsonValue is a
/// double, which cannot hold counts such as 2^63 - 1).
std::optional<quint64> rawUInt(const QByteArray& json, const QString& key)
{
    const QRegularExpression re("\"" + QRegularExpression::escape(key) + "\"\\s*:\\s*(\\d+)[\\s,}]");
    const QRegularExpressionMatch m = re.match(QString::fromUtf8(json));
    if (!m.hasMatch())
        return std::nullopt;
    bool ok = false;
    const quint64 v = m.captured(1).toULongLong(&ok);
    return ok ? std::optional<quint64>(v) : std::nullopt;
}

std::optional<QList<quint64>> rawUIntArray(const QByteArray& json, const QString& key)
{
    const QRegularExpression re("\"" + QRegularExpression::escape(key) + "\"\\s*:\\s*\\[([^\\]]*)\\]");
    const QRegularExpressionMatch m = re.match(QString::fromUtf8(json));
    if (!m.hasMatch())
        return std::nullopt;
    QList<quint64> values;
    const QString body = m.captured(1).trimmed();
    if (body.isEmpty())
        return values;
    for (const QString& item : body.split(',')) {
        bool ok = false;
        values.append(item.trimmed().toULongLong(&ok));
        if (!ok)
            return std::nullopt;
    }
    return values;
}

QList<quint64> toList(const std::vector<std::uint64_t>& v)
{
    return QList<quint64>(v.begin(), v.end());
}

QString listText(const QList<quint64>& v)
{
    QStringList s;
    for (quint64 x : v)
        s << QString::number(x);
    return "[" + s.join(", ") + "]";
}

// ---------------------------------------------------------------- files

QByteArray readBytes(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return "<unreadable>";
    return f.readAll();
}

bool writeBytes(const QString& path, const QByteArray& bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly | QIODevice::Truncate) && f.write(bytes) == bytes.size();
}

/// Everything under `root` (hidden files included, symlinks not followed):
/// relative path -> type, mode and contents. Equal snapshots mean no file
/// was created, removed, replaced by another kind of entry or changed.
QMap<QString, QByteArray> snapshot(const QString& root)
{
    QMap<QString, QByteArray> s;
    QDirIterator it(root, QDir::AllEntries | QDir::Hidden | QDir::System | QDir::NoDotAndDotDot,
                    QDirIterator::Subdirectories);
    const QDir base(root);
    while (it.hasNext()) {
        const QString path = it.next();
        struct stat st {};
        QByteArray entry;
        if (::lstat(QFile::encodeName(path).constData(), &st) != 0)
            entry = "<lstat failed>";
        else if (S_ISLNK(st.st_mode))
            entry = "link -> " + QFile::encodeName(QFileInfo(path).symLinkTarget());
        else if (S_ISDIR(st.st_mode))
            entry = "dir " + QByteArray::number(st.st_mode & 07777, 8);
        else
            entry = "file " + QByteArray::number(st.st_mode & 07777, 8) + " " + readBytes(path).toHex();
        s.insert(base.relativeFilePath(path), entry);
    }
    return s;
}

QString snapshotDiff(const QMap<QString, QByteArray>& before, const QMap<QString, QByteArray>& after)
{
    QStringList d;
    for (auto it = before.begin(); it != before.end(); ++it)
        if (!after.contains(it.key()))
            d << "removed " + it.key();
        else if (after.value(it.key()) != it.value())
            d << "changed " + it.key();
    for (auto it = after.begin(); it != after.end(); ++it)
        if (!before.contains(it.key()))
            d << "created " + it.key();
    return d.join("; ");
}

#define VERIFY_UNCHANGED(before, after)                                                                                \
    QVERIFY2((before) == (after), qPrintable("the directory changed: " + snapshotDiff((before), (after))))

/// A small project with solid voxels and metadata, written by the library
/// (not by the CLI under test): levels 4 (indices 0..15), 0.1 m voxels.
Project sampleProject()
{
    Project p{VoxelGrid(4, GridFrame(0.1, {1, -2, 3})), {}};
    p.grid.tree().fillBox({{1, 2, 3}, {6, 5, 4}});
    p.grid.tree().setSolid(15, 0, 9, true);
    p.metadata["created_by"] = "TestCli";
    p.metadata["note"] = "keep me";
    return p;
}

QString nativePath(const QString& dir, const QString& name)
{
    return QDir(dir).filePath(name);
}

bool saveSample(const QString& path)
{
    try {
        ProjectFile::save(QFile::encodeName(path).toStdString(), sampleProject());
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

std::optional<Project> tryLoad(const QString& path, QString* why = nullptr)
{
    try {
        return ProjectFile::load(QFile::encodeName(path).toStdString());
    } catch (const std::exception& e) {
        if (why)
            *why = e.what();
        return std::nullopt;
    }
}

/// "fill X0 Y0 Z0 X1 Y1 Z1" or "clear ..." as used by the edit tables.
struct Edit {
    bool solid = true;
    qint64 c[6] = {};
    Box box() const
    {
        return {{std::min(c[0], c[3]), std::min(c[1], c[4]), std::min(c[2], c[5])},
                {std::max(c[0], c[3]), std::max(c[1], c[4]), std::max(c[2], c[5])}};
    }
    QStringList args(const QString& file) const
    {
        QStringList a{solid ? "fill-box" : "clear-box"};
        for (qint64 v : c)
            a << QString::number(v);
        return a << file;
    }
};

std::optional<Edit> parseEdit(const QString& text)
{
    const QStringList w = text.split(' ', Qt::SkipEmptyParts);
    if (w.size() != 7 || (w[0] != "fill" && w[0] != "clear"))
        return std::nullopt;
    Edit e;
    e.solid = w[0] == "fill";
    for (int i = 0; i < 6; ++i) {
        bool ok = false;
        e.c[i] = w[i + 1].toLongLong(&ok);
        if (!ok)
            return std::nullopt;
    }
    return e;
}

/// Drops to user and group nobody; runs in the child, so no Qt and no tests.
void becomeNobody()
{
    if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0)
        ::_exit(97);
}

} // namespace

class TestCli : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();

    void help_data();
    void help();
    void noArguments();

    void newProject_data();
    void newProject();
    void newRefusesToOverwrite_data();
    void newRefusesToOverwrite();
    void optionsInAnyOrder();

    void edits_data();
    void edits();

    void userErrors_data();
    void userErrors();
    void everyFlippedByteIsRejected();
    void hugeEditRunsOutOfMemoryCleanly();

    void readOnlyDirectory_data();
    void readOnlyDirectory();
    void readOnlyDirectoryAsUnprivilegedUser_data();
    void readOnlyDirectoryAsUnprivilegedUser();

    // Regressions of fixed bugs, and one known bug (QEXPECT_FAIL).
    void newWithUnstatableOutputPath_data();
    void newWithUnstatableOutputPath();
    void editThroughSymlinkUpdatesTheTarget();
    void fileNameWithNewlineStillGivesOneLine();
    void fileNameStartingWithADashAfterDoubleDash();
    void failedWriteToStdoutIsAnError_data();
    void failedWriteToStdoutIsAnError();

    // voxelize, raycast and ao
    void voxelizeMatchesTheCore_data();
    void voxelizeMatchesTheCore();
    void voxelizeBadMeshNamesTheFile_data();
    void voxelizeBadMeshNamesTheFile();
    void raycastHitsAFilledBox();
    void aoIsStoredAndReported();
    void aoEditsKeepStoredAoCurrent();
    void aoRefusesBadSettings_data();
    void aoRefusesBadSettings();

private:
    void checkReadOnlyDirectory(bool asNobody);
};

void TestCli::initTestCase()
{
    const QFileInfo cli(QStringLiteral(VOXTREE_CLI_PATH));
    QVERIFY2(cli.isFile() && cli.isExecutable(), VOXTREE_CLI_PATH " is not an executable file");
}

// ---------------------------------------------------------------- help

void TestCli::help_data()
{
    QTest::addColumn<QString>("flag");
    QTest::newRow("--help") << "--help";
    QTest::newRow("-h") << "-h";
    QTest::newRow("help") << "help";
}

void TestCli::help()
{
    QFETCH(QString, flag);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Run r = runCli(dir.path(), {flag});
    VERIFY_SUCCESS(r);
    const QString out = QString::fromUtf8(r.out);
    QVERIFY2(out.startsWith("usage: voxtree "), qPrintable(out));
    for (const char* command : {"info", "new", "fill-box", "clear-box"}) {
        const QRegularExpression line(QStringLiteral("^  %1 ").arg(command), QRegularExpression::MultilineOption);
        QVERIFY2(line.match(out).hasMatch(), qPrintable(QStringLiteral("'%1' not listed:\n%2").arg(command, out)));
    }
    for (const char* option : {"--levels", "--voxel-size", "--origin", "-o ", "--force", "--json"})
        QVERIFY2(out.contains(option), option);
    QVERIFY(dir.isValid());
    QVERIFY2(snapshot(dir.path()).isEmpty(), "--help created files");
}

void TestCli::noArguments()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Run r = runCli(dir.path(), {});
    QVERIFY2(r.finished && r.status == QProcess::NormalExit, qPrintable(r.describe()));
    QCOMPARE(r.code, 1);
    QVERIFY2(r.out.isEmpty(), qPrintable(r.describe()));
    QVERIFY2(r.err.startsWith("usage: voxtree "), qPrintable(r.describe()));
    for (const char* command : {"info", "new", "fill-box", "clear-box"})
        QVERIFY2(r.err.contains(QByteArray("  ") + command + " "), command);
}

// ---------------------------------------------------------------- new

void TestCli::newProject_data()
{
    QTest::addColumn<int>("levels");
    QTest::addColumn<QString>("voxelSize");
    QTest::addColumn<QStringList>("origin"); // empty: no --origin
    QTest::addColumn<qint64>("vx");          // expected global index of voxel (0, 0, 0)
    QTest::addColumn<qint64>("vy");
    QTest::addColumn<qint64>("vz");
    QTest::addColumn<double>("wx"); // expected world position of its min corner
    QTest::addColumn<double>("wy");
    QTest::addColumn<double>("wz");

    QTest::newRow("no --origin") << 4 << "0.5" << QStringList{} << 0LL << 0LL << 0LL << 0.0 << 0.0 << 0.0;
    QTest::newRow("zero origin") << 3 << "1" << QStringList{"0", "0", "0"} << 0LL << 0LL << 0LL << 0.0 << 0.0 << 0.0;
    // -1.005 / 0.01 is -100.5: snapped DOWN to voxel -101; 1.005 lies in voxel 100.
    QTest::newRow("snap down, cm voxels")
        << 6 << "0.01" << QStringList{"-1.005", "1.005", "-0.001"} << -101LL << 100LL << -1LL << -1.01 << 1.0 << -0.01;
    // 0.3 / 0.1 is 2.9999999999999996 in doubles, but 0.3 is exactly voxel 3.
    QTest::newRow("decimal boundaries") << 5 << "0.1" << QStringList{"0.3", "-0.3", "0.7"} << 3LL << -3LL << 7LL << 0.3
                                        << -0.3 << 0.7;
    QTest::newRow("quarter metres") << 2 << "0.25" << QStringList{"0.3", "-0.3", "1"} << 1LL << -2LL << 4LL << 0.25
                                    << -0.5 << 1.0;
    QTest::newRow("negative, 2 m voxels")
        << 3 << "2" << QStringList{"-3", "-4", "5"} << -2LL << -2LL << 2LL << -4.0 << -4.0 << 4.0;
    QTest::newRow("far, mm voxels, 21 levels")
        << 21 << "1e-3" << QStringList{"1e6", "-1e6", "123456.7891"} << 1000000000LL << -1000000000LL << 123456789LL
        << 1e6 << -1e6 << 123456.789;
    QTest::newRow("1 level") << 1 << "3" << QStringList{"-0.5", "7", "-7"} << -1LL << 2LL << -3LL << -3.0 << 6.0
                             << -9.0;
    QTest::newRow("smallest voxel") << 8 << "1e-9" << QStringList{"1e-6", "0", "-2.5e-9"} << 1000LL << 0LL << -3LL
                                    << 1e-6 << 0.0 << -3e-9;
    QTest::newRow("largest voxel") << 2 << "1e9" << QStringList{"-1", "1", "2.5e9"} << -1LL << 0LL << 2LL << -1e9 << 0.0
                                   << 2e9;
}

void TestCli::newProject()
{
    QFETCH(int, levels);
    QFETCH(QString, voxelSize);
    QFETCH(QStringList, origin);
    QFETCH(qint64, vx);
    QFETCH(qint64, vy);
    QFETCH(qint64, vz);
    QFETCH(double, wx);
    QFETCH(double, wy);
    QFETCH(double, wz);

    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QStringList args{"new", "--levels", QString::number(levels), "--voxel-size", voxelSize};
    if (!origin.isEmpty())
        args << "--origin" << origin;
    args << "-o"
         << "p.vxt"
         << "--json";
    const Run r = runCli(dir.path(), args);
    VERIFY_SUCCESS(r);
    PARSE_JSON(j, r.out);

    for (const char* key : {"levels", "voxel_size", "origin", "solid_voxels", "nodes_per_level", "bytes"})
        QVERIFY2(j.contains(key), key);
    QCOMPARE(j.value("action").toString(), QString("new"));
    QCOMPARE(j.value("file").toString(), QString("p.vxt"));
    QCOMPARE(j.value("levels").toInt(-1), levels);
    QCOMPARE(j.value("size_voxels").toDouble(), std::ldexp(1.0, levels));
    QCOMPARE(j.value("voxel_size").toDouble(), voxelSize.toDouble());
    QCOMPARE(rawUInt(r.out, "solid_voxels"), std::optional<quint64>(0));

    const QJsonArray o = j.value("origin").toArray();
    QCOMPARE(o.size(), 3);
    for (const QJsonValue v : o)
        QVERIFY2(v.isDouble(), "origin must hold 3 numbers");
    QCOMPARE(o[0].toDouble(), wx);
    QCOMPARE(o[1].toDouble(), wy);
    QCOMPARE(o[2].toDouble(), wz);
    const QJsonArray ov = j.value("origin_voxels").toArray();
    QCOMPARE(ov.size(), 3);
    QCOMPARE(qint64(ov[0].toDouble()), vx);
    QCOMPARE(qint64(ov[1].toDouble()), vy);
    QCOMPARE(qint64(ov[2].toDouble()), vz);

    // An empty tree has no nodes at all, not even a root.
    const std::optional<QList<quint64>> nodes = rawUIntArray(r.out, "nodes_per_level");
    QVERIFY(nodes.has_value());
    QCOMPARE(nodes->size(), levels + 1);
    QCOMPARE(*nodes, QList<quint64>(levels + 1, 0));
    QCOMPARE(j.value("nodes_per_level").toArray().size(), levels + 1);
    const Octree empty(levels);
    QCOMPARE(*nodes, toList(empty.nodesPerLevel()));
    QCOMPARE(rawUInt(r.out, "bytes"), std::optional<quint64>(empty.bytes()));

    // The file holds exactly what the JSON says.
    const QString file = nativePath(dir.path(), "p.vxt");
    QVERIFY(QFileInfo(file).isFile());
    QString why;
    const std::optional<Project> p = tryLoad(file, &why);
    QVERIFY2(p.has_value(), qPrintable(why));
    QCOMPARE(p->grid.levels(), levels);
    QVERIFY(p->grid.tree().empty());
    QCOMPARE(p->grid.frame().voxelSize(), voxelSize.toDouble());
    QVERIFY(p->grid.frame().voxelSize() == j.value("voxel_size").toDouble()); // exact
    QCOMPARE(p->grid.frame().origin(), (Index3{vx, vy, vz}));
    const glm::dvec3 w = p->grid.frame().originWorld();
    QVERIFY2(w.x == o[0].toDouble() && w.y == o[1].toDouble() && w.z == o[2].toDouble(),
             "the JSON origin does not read back as the file's origin exactly");
    QCOMPARE(toList(p->grid.tree().nodesPerLevel()), *nodes);
    QCOMPARE(quint64(p->grid.tree().bytes()), *rawUInt(r.out, "bytes"));
    QCOMPARE(QString::fromStdString(p->metadata.at("created_by")), QString("voxtree new"));
    // Nothing else was left behind (the atomic save's temporary file).
    QCOMPARE(snapshot(dir.path()).keys(), QStringList{"p.vxt"});
}

void TestCli::newRefusesToOverwrite_data()
{
    QTest::addColumn<QString>("existing");
    QTest::newRow("a project") << "project";
    QTest::newRow("a text file") << "text";
    QTest::newRow("an empty file") << "empty";
}

void TestCli::newRefusesToOverwrite()
{
    QFETCH(QString, existing);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString file = nativePath(dir.path(), "p.vxt");
    if (existing == "project")
        QVERIFY(saveSample(file));
    else
        QVERIFY(writeBytes(file, existing == "text" ? QByteArray("my notes, not a project\n") : QByteArray()));
    const auto before = snapshot(dir.path());

    const QStringList args{"new", "--levels", "5", "--voxel-size", "0.5", "-o", "p.vxt", "--json"};
    const Run refused = runCli(dir.path(), args);
    VERIFY_USER_ERROR(refused, "'p.vxt' already exists; pass --force");
    VERIFY_UNCHANGED(before, snapshot(dir.path()));

    const Run forced = runCli(dir.path(), QStringList(args) << "--force");
    VERIFY_SUCCESS(forced);
    PARSE_JSON(j, forced.out);
    QCOMPARE(j.value("levels").toInt(), 5);
    QCOMPARE(j.value("solid_voxels").toInt(-1), 0);
    const std::optional<Project> p = tryLoad(file);
    QVERIFY(p.has_value());
    QCOMPARE(p->grid.levels(), 5);
    QCOMPARE(p->grid.frame(), GridFrame(0.5, {0, 0, 0}));
    QVERIFY(p->grid.tree().empty());
    QCOMPARE(p->metadata.size(), std::size_t(1)); // a new project, not the old one's metadata
    QCOMPARE(snapshot(dir.path()).keys(), QStringList{"p.vxt"});
}

void TestCli::optionsInAnyOrder()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    // Options before, between and after positionals; negative option values.
    const Run made = runCli(dir.path(), {"new", "-o", "p.vxt", "--json", "--origin", "-1", "-2", "-3.5", "--voxel-size",
                                         "0.5", "--levels", "3"});
    VERIFY_SUCCESS(made);
    PARSE_JSON(a, made.out);
    QCOMPARE(a.value("levels").toInt(), 3);
    const QJsonArray ov = a.value("origin_voxels").toArray();
    QCOMPARE(ov.size(), 3);
    QCOMPARE(ov[0].toInt(), -2);
    QCOMPARE(ov[1].toInt(), -4);
    QCOMPARE(ov[2].toInt(), -7);

    const Run filled = runCli(dir.path(), {"fill-box", "--json", "7", "0", "7", "6", "1", "5", "p.vxt"});
    VERIFY_SUCCESS(filled);
    PARSE_JSON(b, filled.out);
    QCOMPARE(b.value("action").toString(), QString("fill-box"));
    QCOMPARE(rawUInt(filled.out, "solid_voxels"), std::optional<quint64>(2 * 2 * 3));

    const Run cleared = runCli(dir.path(), {"clear-box", "6", "1", "--json", "5", "7", "0", "5", "p.vxt"});
    VERIFY_SUCCESS(cleared);
    PARSE_JSON(c, cleared.out);
    QCOMPARE(c.value("action").toString(), QString("clear-box"));
    QCOMPARE(rawUInt(cleared.out, "solid_voxels"), std::optional<quint64>(2 * 2 * 3 - 2 * 2 * 1));

    // Without --json the same summary is text.
    const Run text = runCli(dir.path(), {"info", "p.vxt"});
    VERIFY_SUCCESS(text);
    const QString t = QString::fromUtf8(text.out);
    QVERIFY2(t.startsWith("p.vxt\n"), qPrintable(t));
    QVERIFY2(QRegularExpression("levels\\s+3 \\(8 voxels per axis\\)").match(t).hasMatch(), qPrintable(t));
    QVERIFY2(QRegularExpression("solid voxels\\s+8\\n").match(t).hasMatch(), qPrintable(t));
    QVERIFY2(QRegularExpression("\\(voxel -2 -4 -7\\)").match(t).hasMatch(), qPrintable(t));
    QVERIFY2(!QJsonDocument::fromJson(text.out).isObject(), "info without --json printed JSON");
}

// ---------------------------------------------------------------- edits

void TestCli::edits_data()
{
    QTest::addColumn<int>("levels");
    QTest::addColumn<QStringList>("edits");
    QTest::addColumn<quint64>("solid");            // worked out by hand
    QTest::addColumn<QList<quint64>>("handNodes"); // worked out by hand; empty: not given

    QTest::newRow("one voxel") << 4 << QStringList{"fill 3 3 3 3 3 3"} << quint64(1) << QList<quint64>{1, 1, 1, 1, 1};
    QTest::newRow("aligned 2x2x2") << 3 << QStringList{"fill 0 0 0 1 1 1"} << quint64(8) << QList<quint64>{0, 1, 1, 1};
    QTest::newRow("aligned 4x4x4") << 4 << QStringList{"fill 4 0 8 7 3 11"} << quint64(64)
                                   << QList<quint64>{0, 0, 1, 1, 1};
    QTest::newRow("whole grid") << 3 << QStringList{"fill 0 0 0 7 7 7"} << quint64(512) << QList<quint64>{0, 0, 0, 1};
    QTest::newRow("corners in order") << 5 << QStringList{"fill 1 2 3 4 6 8"} << quint64(4 * 5 * 6) << QList<quint64>{};
    QTest::newRow("corners reversed") << 5 << QStringList{"fill 4 6 8 1 2 3"} << quint64(4 * 5 * 6) << QList<quint64>{};
    QTest::newRow("corners mixed") << 4 << QStringList{"fill 4 2 8 1 6 3"} << quint64(4 * 5 * 6) << QList<quint64>{};
    QTest::newRow("far corner voxel") << 6 << QStringList{"fill 63 63 63 63 63 63"} << quint64(1)
                                      << QList<quint64>{1, 1, 1, 1, 1, 1, 1};
    QTest::newRow("1 level, all") << 1 << QStringList{"fill 1 1 1 0 0 0"} << quint64(8) << QList<quint64>{0, 1};
    QTest::newRow("1 level, one voxel") << 1 << QStringList{"fill 1 0 1 1 0 1"} << quint64(1) << QList<quint64>{1, 1};
    QTest::newRow("disjoint fills add up")
        << 5 << QStringList{"fill 0 0 0 1 1 1", "fill 10 10 10 12 12 12"} << quint64(8 + 27) << QList<quint64>{};
    QTest::newRow("overlapping fills") << 4 << QStringList{"fill 0 0 0 3 3 3", "fill 2 2 2 5 5 5"}
                                       << quint64(64 + 64 - 8) << QList<quint64>{};
    QTest::newRow("same fill twice") << 4 << QStringList{"fill 1 1 1 2 3 4", "fill 2 3 4 1 1 1"} << quint64(2 * 3 * 4)
                                     << QList<quint64>{};
    // 7 full level-1 nodes and one with 7 voxels: 7 voxels, 8 nodes, 1 root.
    QTest::newRow("full minus one voxel")
        << 2 << QStringList{"fill 0 0 0 3 3 3", "clear 0 0 0 0 0 0"} << quint64(63) << QList<quint64>{7, 8, 1};
    QTest::newRow("clear a hole") << 3 << QStringList{"fill 0 0 0 7 7 7", "clear 5 5 5 2 2 2"} << quint64(512 - 64)
                                  << QList<quint64>{};
    QTest::newRow("clear an empty grid") << 4 << QStringList{"clear 0 0 0 15 15 15"} << quint64(0)
                                         << QList<quint64>{0, 0, 0, 0, 0};
    QTest::newRow("fill, clear, refill") << 5
                                         << QStringList{"fill 0 0 0 31 31 31", "clear 0 0 0 31 31 30",
                                                        "fill 3 4 5 3 4 5"}
                                         << quint64(32 * 32 + 1) << QList<quint64>{};
    QTest::newRow("clear everything") << 4 << QStringList{"fill 1 2 3 9 9 9", "clear 15 15 15 0 0 0"} << quint64(0)
                                      << QList<quint64>{0, 0, 0, 0, 0};
    QTest::newRow("thin slabs") << 5 << QStringList{"fill 0 0 7 31 31 7", "fill 7 0 0 7 31 31", "clear 7 7 7 7 7 7"}
                                << quint64(2 * 32 * 32 - 32 - 1) << QList<quint64>{};
    // 2^63 voxels: more than a double holds exactly (JSON read raw).
    QTest::newRow("2^21 cube full") << 21 << QStringList{"fill 0 0 0 2097151 2097151 2097151"} << (quint64(1) << 63)
                                    << (QList<quint64>(21, 0) << 1);
    QTest::newRow("2^21 cube minus a voxel")
        << 21 << QStringList{"fill 2097151 2097151 2097151 0 0 0", "clear 2097151 0 2097151 2097151 0 2097151"}
        << (quint64(1) << 63) - 1 << (QList<quint64>{7} << QList<quint64>(20, 8) << 1);
}

void TestCli::edits()
{
    QFETCH(int, levels);
    QFETCH(QStringList, edits);
    QFETCH(quint64, solid);
    QFETCH(QList<quint64>, handNodes);

    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString file = nativePath(dir.path(), "p.vxt");
    const Run made = runCli(dir.path(), {"new", "--levels", QString::number(levels), "--voxel-size", "0.05", "--origin",
                                         "1", "-2", "0.3", "-o", "p.vxt"});
    VERIFY_SUCCESS(made);
    QVERIFY2(!made.out.isEmpty(), "new without --json prints a summary");
    const std::optional<Project> created = tryLoad(file);
    QVERIFY(created.has_value());
    const GridFrame frame = created->grid.frame();
    QCOMPARE(frame, GridFrame(0.05, {20, -40, 6}));

    // The same edits applied to an Octree here and, for small grids, to a
    // plain voxel array (independent of the octree code).
    Octree expected(levels);
    const std::int64_t n = std::int64_t{1} << levels;
    const bool bruteForce = levels <= 5;
    std::vector<char> voxels(bruteForce ? std::size_t(n * n * n) : 0, 0);

    for (const QString& text : edits) {
        const std::optional<Edit> e = parseEdit(text);
        QVERIFY2(e.has_value(), qPrintable(text));
        const Run r = runCli(dir.path(), e->args("p.vxt") << "--json");
        VERIFY_SUCCESS(r);
        PARSE_JSON(j, r.out);
        QCOMPARE(j.value("action").toString(), QString(e->solid ? "fill-box" : "clear-box"));

        const Box b = e->box();
        expected.fillBox(b, e->solid);
        if (bruteForce)
            for (std::int64_t z = b.min.z; z <= b.max.z; ++z)
                for (std::int64_t y = b.min.y; y <= b.max.y; ++y)
                    for (std::int64_t x = b.min.x; x <= b.max.x; ++x)
                        voxels[std::size_t((z * n + y) * n + x)] = e->solid;

        QCOMPARE(rawUInt(r.out, "solid_voxels"), std::optional<quint64>(expected.solidVoxelCount()));
        QCOMPARE(rawUIntArray(r.out, "nodes_per_level"), std::optional(toList(expected.nodesPerLevel())));
        // Saved in place after every edit.
        QString why;
        const std::optional<Project> p = tryLoad(file, &why);
        QVERIFY2(p.has_value(), qPrintable(why));
        QVERIFY2(p->grid.tree() == expected, qPrintable("after '" + text + "' the file holds other voxels"));
    }
    QCOMPARE(expected.solidVoxelCount(), solid); // the reference agrees with the hand count

    const Run info = runCli(dir.path(), {"info", "p.vxt", "--json"});
    VERIFY_SUCCESS(info);
    PARSE_JSON(j, info.out);
    QVERIFY(!j.contains("action"));
    QCOMPARE(j.value("levels").toInt(), levels);
    QCOMPARE(rawUInt(info.out, "solid_voxels"), std::optional<quint64>(solid));
    const std::optional<QList<quint64>> nodes = rawUIntArray(info.out, "nodes_per_level");
    QVERIFY(nodes.has_value());
    QCOMPARE(nodes->size(), levels + 1);
    QVERIFY2(*nodes == toList(expected.nodesPerLevel()),
             qPrintable("CLI " + listText(*nodes) + " vs Octree " + listText(toList(expected.nodesPerLevel()))));
    if (!handNodes.isEmpty())
        QVERIFY2(*nodes == handNodes, qPrintable("CLI " + listText(*nodes) + " vs by hand " + listText(handNodes)));
    QCOMPARE(rawUInt(info.out, "bytes"), std::optional<quint64>(expected.bytes()));
    if (solid < (quint64(1) << 53))
        QCOMPARE(j.value("solid_voxels").toDouble(), double(solid));

    // Reloading gives the same project: voxels, frame and metadata.
    const std::optional<Project> p = tryLoad(file);
    QVERIFY(p.has_value());
    QVERIFY(p->grid.tree() == expected);
    QCOMPARE(p->grid.frame(), frame);
    QCOMPARE(p->metadata, created->metadata);
    QCOMPARE(p->grid.tree().solidVoxelCount(), solid);
    if (bruteForce) {
        std::uint64_t count = 0;
        for (std::int64_t z = 0; z < n; ++z)
            for (std::int64_t y = 0; y < n; ++y)
                for (std::int64_t x = 0; x < n; ++x) {
                    const bool want = voxels[std::size_t((z * n + y) * n + x)] != 0;
                    count += want;
                    if (p->grid.tree().isSolid(x, y, z) != want)
                        QFAIL(qPrintable(QStringLiteral("voxel (%1, %2, %3) should be %4")
                                             .arg(x)
                                             .arg(y)
                                             .arg(z)
                                             .arg(want ? "solid" : "empty")));
                }
        QCOMPARE(count, solid);
    }
    QCOMPARE(snapshot(dir.path()).keys(), QStringList{"p.vxt"});
}

// ---------------------------------------------------------------- user errors

void TestCli::userErrors_data()
{
    // setup: what p.vxt is before the command runs:
    //   project (the sample: 4 levels, voxel indices 0..15), none, dir,
    //   empty, text:<contents>, trunc:<n> (first n bytes of the sample; n < 0
    //   counts from the end), flip:<offset> (one byte of the sample XOR 0xFF;
    //   offset < 0 counts from the end), loop (a symlink to itself).
    QTest::addColumn<QString>("setup");
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("needle"); // must appear in the message

    const QString longName = QString(300, 'a') + ".vxt";
    const auto row = [](const char* tag, const char* setup, const QStringList& args, const char* needle) {
        QTest::newRow(tag) << QString(setup) << args << QString(needle);
    };
    const auto box = [](const char* cmd, const QStringList& corners, const QString& file = "p.vxt") {
        return QStringList{cmd} << corners << file;
    };
    const QStringList newArgs{"new", "--levels", "3", "--voxel-size", "0.5", "-o", "x.vxt"};

    // Boxes outside the grid (indices 0..15).
    const char* outside = "the box reaches outside the grid, whose voxel indices run from 0 to 15 on each axis; "
                          "'p.vxt' is unchanged";
    row("fill-box x = 16", "project", box("fill-box", {"0", "0", "0", "16", "0", "0"}), outside);
    row("fill-box x = -1", "project", box("fill-box", {"-1", "0", "0", "0", "0", "0"}), outside);
    row("fill-box all negative", "project", box("fill-box", {"-5", "-5", "-5", "-1", "-1", "-1"}), outside);
    row("fill-box z = 16, reversed", "project", box("fill-box", {"0", "0", "16", "0", "0", "15"}), outside);
    row("fill-box huge", "project", box("fill-box", {"0", "0", "0", "1000000", "1000000", "1000000"}), outside);
    row("fill-box int64 max", "project", box("fill-box", {"0", "0", "0", "0", "9223372036854775807", "0"}), outside);
    row("fill-box int64 min", "project", box("fill-box", {"-9223372036854775808", "0", "0", "0", "0", "0"}), outside);
    row("clear-box y = 16", "project", box("clear-box", {"0", "16", "0", "0", "0", "0"}),
        "clear-box: the box reaches outside the grid");

    // Coordinates that are not integers.
    row("X0 = 1.5", "project", box("fill-box", {"1.5", "0", "0", "1", "1", "1"}), "X0 must be an integer, not '1.5'");
    row("Y0 = abc", "project", box("fill-box", {"0", "abc", "0", "1", "1", "1"}), "Y0 must be an integer, not 'abc'");
    row("Z0 empty", "project", box("fill-box", {"0", "0", "", "1", "1", "1"}), "Z0 must be an integer, not ''");
    row("X1 = 0x10", "project", box("fill-box", {"0", "0", "0", "0x10", "1", "1"}), "X1 must be an integer");
    row("Y1 = 1e3", "project", box("fill-box", {"0", "0", "0", "1", "1e3", "1"}), "Y1 must be an integer");
    row("Z1 = ' 1'", "project", box("fill-box", {"0", "0", "0", "1", "1", " 1"}), "Z1 must be an integer");
    row("Z1 = 2nd", "project", box("clear-box", {"0", "0", "0", "1", "1", "2nd"}), "Z1 must be an integer");
    row("X0 = nan", "project", box("clear-box", {"nan", "0", "0", "1", "1", "1"}), "X0 must be an integer");
    row("X1 beyond int64", "project", box("fill-box", {"0", "0", "0", "99999999999999999999", "0", "0"}),
        "X1 '99999999999999999999' is out of range");

    // Files that are not (readable) projects.
    const QStringList unit{"0", "0", "0", "1", "1", "1"};
    row("info, missing file", "none", {"info", "p.vxt"}, "cannot open 'p.vxt': No such file or directory");
    row("fill-box, missing file", "none", box("fill-box", unit), "cannot open 'p.vxt': No such file or directory");
    row("clear-box, missing dir", "none", box("clear-box", unit, "nodir/p.vxt"), "cannot open 'nodir/p.vxt'");
    row("info, name too long", "none", {"info", longName}, "File name too long");
    row("info, symlink loop", "loop", {"info", "p.vxt"}, "Too many levels of symbolic links");
    row("info, directory", "dir", {"info", "p.vxt"}, "cannot open 'p.vxt': it is a directory");
    row("fill-box, directory", "dir", box("fill-box", unit), "cannot open 'p.vxt': it is a directory");
    row("info, empty file", "empty", {"info", "p.vxt"}, "cannot open 'p.vxt': the file is empty");
    row("fill-box, empty file", "empty", box("fill-box", unit), "the file is empty");
    row("info, garbage", "text:" + QByteArray(64, 'x'), {"info", "p.vxt"}, "not a Voxtree project file");
    row("fill-box, garbage", "text:This is my shopping list, not a voxel project at all.\n", box("fill-box", unit),
        "wrong signature");
    row("clear-box, short garbage", "text:hello\n", box("clear-box", unit), "too short to be a Voxtree project");
    row("info, truncated to 10", "trunc:10", {"info", "p.vxt"}, "too short");
    row("info, truncated to 31", "trunc:31", {"info", "p.vxt"}, "too short");
    row("info, truncated to 32", "trunc:32", {"info", "p.vxt"}, "it is truncated");
    row("fill-box, truncated to 100", "trunc:100", box("fill-box", unit), "it is truncated");
    row("clear-box, last byte cut", "trunc:-1", box("clear-box", unit), "it is truncated");
    row("info, flipped magic", "flip:0", {"info", "p.vxt"}, "wrong signature");
    row("info, flipped magic end", "flip:7", {"info", "p.vxt"}, "wrong signature");
    row("info, flipped version", "flip:8", {"info", "p.vxt"}, "format version");
    row("info, flipped section count", "flip:12", {"info", "p.vxt"}, "sections");
    row("info, flipped size", "flip:16", {"info", "p.vxt"}, "its header says");
    row("info, flipped header crc", "flip:24", {"info", "p.vxt"}, "checksum mismatch");
    row("info, flipped reserved field", "flip:28", {"info", "p.vxt"}, "reserved field is not zero");
    row("fill-box, flipped table entry", "flip:40", box("fill-box", unit), "checksum mismatch");
    row("fill-box, flipped frame", "flip:128", box("fill-box", unit), "section FRAM is corrupted");
    row("clear-box, flipped tree", "flip:170", box("clear-box", unit), "section TREE is corrupted");
    row("fill-box, flipped last byte", "flip:-1", box("fill-box", unit), "section META is corrupted");

    // Commands and options.
    row("unknown command", "project", {"frobnicate", "p.vxt"}, "unknown command 'frobnicate' (see 'voxtree --help')");
    row("command in capitals", "project", {"INFO", "p.vxt"}, "unknown command 'INFO'");
    row("empty command", "project", {"", "p.vxt"}, "unknown command ''");
    row("--version", "project", {"--version"}, "unknown command '--version'");
    row("info --verbose", "project", {"info", "p.vxt", "--verbose"}, "info: unknown option '--verbose'");
    row("info -j", "project", {"info", "-j", "p.vxt"}, "unknown option '-j'");
    row("fill-box --force", "project", box("fill-box", unit) << "--force", "fill-box: unknown option '--force'");
    row("clear-box --all", "project", QStringList{"clear-box", "--all", "p.vxt"}, "unknown option '--all'");
    row("new --colour", "project",
        QStringList(newArgs) << "--colour"
                             << "red",
        "new: unknown option '--colour'");
    row("-o without value", "project", {"new", "--levels", "3", "--voxel-size", "0.5", "-o"},
        "option '-o' needs 1 value(s)");
    row("--origin with 2 values", "project",
        QStringList(newArgs) << "--origin"
                             << "1"
                             << "2",
        "option '--origin' needs 3 value(s)");
    row("--levels without value", "project", {"new", "--levels"}, "option '--levels' needs 1 value(s)");
    row("--voxel-size without value", "project", {"new", "-o", "x.vxt", "--levels", "3", "--voxel-size"},
        "option '--voxel-size' needs 1 value(s)");
    row("--levels missing", "project", {"new", "--voxel-size", "0.5", "-o", "x.vxt"}, "option '--levels' is required");
    row("--voxel-size missing", "project", {"new", "--levels", "3", "-o", "x.vxt"},
        "option '--voxel-size' is required");
    row("-o missing", "project", {"new", "--levels", "3", "--voxel-size", "0.5"}, "option '-o' is required");
    row("new alone", "project", {"new"}, "option '--levels' is required");
    row("--levels twice", "project",
        QStringList(newArgs) << "--levels"
                             << "4",
        "option '--levels' is given twice");
    row("--json twice", "project", {"info", "--json", "p.vxt", "--json"}, "option '--json' is given twice");

    // Levels and voxel sizes out of range.
    const auto withLevels = [](const QString& levels) {
        return QStringList{"new", "--levels", levels, "--voxel-size", "0.5", "-o", "x.vxt"};
    };
    row("levels 0", "project", withLevels("0"), "--levels must be between 1 and 21, not 0");
    row("levels 22", "project", withLevels("22"), "--levels must be between 1 and 21, not 22");
    row("levels -1", "project", withLevels("-1"), "--levels must be between 1 and 21, not -1");
    row("levels 3.5", "project", withLevels("3.5"), "--levels must be an integer, not '3.5'");
    row("levels abc", "project", withLevels("abc"), "--levels must be an integer, not 'abc'");
    row("levels empty", "project", withLevels(""), "--levels must be an integer, not ''");
    const auto withSize = [](const QString& size) {
        return QStringList{"new", "--levels", "3", "--voxel-size", size, "-o", "x.vxt"};
    };
    const char* sizeRange = "m is outside the supported range [1e-09, 1e+09] m";
    row("voxel size 0", "project", withSize("0"), sizeRange);
    row("voxel size -1", "project", withSize("-1"), sizeRange);
    row("voxel size 1e12", "project", withSize("1e12"), sizeRange);
    row("voxel size 1e-10", "project", withSize("1e-10"), sizeRange);
    row("voxel size nan", "project", withSize("nan"), "--voxel-size must be a finite number, not 'nan'");
    row("voxel size inf", "project", withSize("inf"), "--voxel-size must be a finite number, not 'inf'");
    row("voxel size -inf", "project", withSize("-inf"), "--voxel-size must be a finite number, not '-inf'");
    row("voxel size 1e999", "project", withSize("1e999"), "--voxel-size must be a finite number");
    row("voxel size abc", "project", withSize("abc"), "--voxel-size must be a finite number, not 'abc'");
    row("voxel size 0.1m", "project", withSize("0.1m"), "--voxel-size must be a finite number, not '0.1m'");
    const auto withOrigin = [](const char* size, const QStringList& origin) {
        return QStringList{"new", "--levels", "3", "--voxel-size", size, "-o", "x.vxt", "--origin"} << origin;
    };
    row("origin X nan", "project", withOrigin("1", {"nan", "0", "0"}), "origin X must be a finite number");
    row("origin Y inf", "project", withOrigin("1", {"0", "inf", "0"}), "origin Y must be a finite number");
    row("origin Z abc", "project", withOrigin("1", {"0", "0", "abc"}), "origin Z must be a finite number");
    row("origin out of reach", "project", withOrigin("1", {"1e300", "0", "0"}), "not a finite position within reach");
    row("origin beyond the limit", "project", withOrigin("1e-9", {"0", "-17592.185", "0"}),
        "too far from the world origin");

    // Wrong numbers of arguments.
    row("info without file", "project", {"info"}, "info: expected FILE.vxt, got 0 argument(s)");
    row("info with two files", "project", {"info", "p.vxt", "p.vxt"}, "info: expected FILE.vxt, got 2 argument(s)");
    row("fill-box without arguments", "project", {"fill-box"},
        "fill-box: expected X0 Y0 Z0 X1 Y1 Z1 FILE.vxt, got 0 argument(s)");
    row("fill-box without file", "project", {"fill-box", "0", "0", "0", "1", "1", "1"}, "got 6 argument(s)");
    row("fill-box, 5 corners", "project", box("fill-box", {"0", "0", "0", "1", "1"}), "got 6 argument(s)");
    row("clear-box, 3 corners", "project", box("clear-box", {"1", "2", "3"}), "got 4 argument(s)");
    row("fill-box, 8 arguments", "project", box("fill-box", {"0", "0", "0", "1", "1", "1", "1"}), "got 8 argument(s)");
    row("new with a positional", "project", QStringList(newArgs) << "extra",
        "new: expected no positional arguments, got 1 argument(s)");

    // Where `new` cannot write.
    const QStringList toP{"new", "--levels", "3", "--voxel-size", "0.5", "-o", "p.vxt"};
    row("new over a project", "project", toP, "new: 'p.vxt' already exists; pass --force to replace it");
    row("new over a directory", "dir", toP, "new: 'p.vxt' already exists");
    row("new --force over a directory", "dir", QStringList(toP) << "--force", "cannot save 'p.vxt': Is a directory");
    row("new into a missing directory", "project", {"new", "--levels", "3", "--voxel-size", "0.5", "-o", "no/x.vxt"},
        "cannot save 'no/x.vxt': cannot create a file in 'no'");
    row("new --force, name too long", "project",
        {"new", "--levels", "3", "--voxel-size", "0.5", "-o", longName, "--force"}, "File name too long");
    row("new with an empty name", "project", {"new", "--levels", "3", "--voxel-size", "0.5", "-o", ""},
        "cannot save ''");
}

void TestCli::userErrors()
{
    QFETCH(QString, setup);
    QFETCH(QStringList, args);
    QFETCH(QString, needle);

    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString file = nativePath(dir.path(), "p.vxt");
    QVERIFY(saveSample(file));
    const QByteArray sample = readBytes(file);
    QVERIFY(sample.size() > 180); // the offsets in the table are inside it
    const auto cut = [&](const QString& n) {
        const int i = n.toInt();
        return i < 0 ? sample.size() + i : i;
    };
    if (setup == "project") {
    } else if (setup == "none") {
        QVERIFY(QFile::remove(file));
    } else if (setup == "dir") {
        QVERIFY(QFile::remove(file) && QDir(dir.path()).mkdir("p.vxt"));
        QVERIFY(writeBytes(nativePath(dir.path(), "p.vxt/inside.txt"), "untouched"));
    } else if (setup == "empty") {
        QVERIFY(writeBytes(file, {}));
    } else if (setup.startsWith("text:")) {
        QVERIFY(writeBytes(file, setup.mid(5).toUtf8()));
    } else if (setup.startsWith("trunc:")) {
        QVERIFY(writeBytes(file, sample.left(cut(setup.mid(6)))));
    } else if (setup.startsWith("flip:")) {
        QByteArray b = sample;
        const int at = cut(setup.mid(5));
        QVERIFY(at >= 0 && at < b.size());
        b[at] = char(b[at] ^ 0xFF);
        QVERIFY(writeBytes(file, b));
    } else if (setup == "loop") {
        QVERIFY(QFile::remove(file) && QFile::link("p.vxt", file));
    } else {
        QFAIL(qPrintable("unknown setup " + setup));
    }
    const auto before = snapshot(dir.path());
    QVERIFY(!before.isEmpty() || setup == "none");

    const Run r = runCli(dir.path(), args);
    VERIFY_USER_ERROR(r, needle.toUtf8());
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
}

void TestCli::everyFlippedByteIsRejected()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString file = nativePath(dir.path(), "p.vxt");
    QVERIFY(saveSample(file));
    const QByteArray sample = readBytes(file);
    QVERIFY(sample.size() > 100);

    QList<int> accepted;    // offsets whose corruption went unnoticed
    QStringList misbehaved; // offsets with a crash or a malformed error
    for (int at = 0; at < sample.size(); ++at) {
        QByteArray b = sample;
        b[at] = char(b[at] ^ 0x01);
        QVERIFY(writeBytes(file, b));
        const Run r = runCli(dir.path(), {"info", "--json", "p.vxt"});
        if (r.finished && r.status == QProcess::NormalExit && r.code == 0)
            accepted << at;
        else if (!r.finished || r.status != QProcess::NormalExit || r.code != 1 || !r.out.isEmpty() ||
                 !r.err.startsWith("voxtree: cannot open 'p.vxt': ") || r.err.count('\n') != 1)
            misbehaved << QString::number(at) + ": " + r.describe();
        QCOMPARE(readBytes(file), b);
    }
    QVERIFY2(misbehaved.isEmpty(), qPrintable(misbehaved.join("\n")));
    QCOMPARE(accepted, QList<int>{});
}

void TestCli::hugeEditRunsOutOfMemoryCleanly()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Run made = runCli(dir.path(), {"new", "--levels", "21", "--voxel-size", "1", "-o", "p.vxt"});
    VERIFY_SUCCESS(made);
    const auto before = snapshot(dir.path());
    // One voxel short of the whole grid on every axis: three 2^21 x 2^21
    // faces of partial nodes, terabytes of them. The octree's estimate
    // refuses it up front, before allocating, with the figure in the message.
    const Run r = runCli(dir.path(), {"fill-box", "0", "0", "0", "2097150", "2097150", "2097150", "p.vxt"});
    VERIFY_USER_ERROR(r, "filling this box would need about");
    QVERIFY2(r.err.contains("memory budget"), qPrintable(r.describe()));
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
}

// ---------------------------------------------------------------- permissions

void TestCli::readOnlyDirectory_data()
{
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("needle");
    QTest::addColumn<quint64>("solidAfter"); // of ro/p.vxt once the directory is writable again
    const QString inRo = "cannot save 'ro/p.vxt': cannot create a file in 'ro': Permission denied";
    QTest::newRow("fill-box") << QStringList{"fill-box", "0", "0", "0", "15", "15", "15", "ro/p.vxt"} << inRo
                              << quint64(16 * 16 * 16);
    QTest::newRow("clear-box") << QStringList{"clear-box", "0", "0", "0", "15", "15", "15", "ro/p.vxt"} << inRo
                               << quint64(0);
    QTest::newRow("new --force") << QStringList{"new", "--levels", "2",        "--voxel-size",
                                                "1",   "-o",       "ro/p.vxt", "--force"}
                                 << inRo << quint64(0);
    QTest::newRow("new file") << QStringList{"new", "--levels", "2", "--voxel-size", "1", "-o", "ro/q.vxt"}
                              << "cannot save 'ro/q.vxt': cannot create a file in 'ro': Permission denied"
                              << quint64(sampleProject().grid.tree().solidVoxelCount());
}

void TestCli::readOnlyDirectory()
{
    if (::geteuid() == 0)
        QSKIP("running as root, which ignores directory permissions (see readOnlyDirectoryAsUnprivilegedUser)");
    checkReadOnlyDirectory(false);
}

void TestCli::readOnlyDirectoryAsUnprivilegedUser_data()
{
    readOnlyDirectory_data();
}

void TestCli::readOnlyDirectoryAsUnprivilegedUser()
{
    if (::geteuid() != 0)
        QSKIP("not root: readOnlyDirectory covers this");
    checkReadOnlyDirectory(true);
}

/// A project in a directory nobody may write to: every command that would
/// save fails cleanly and leaves the directory as it was; once the
/// directory is writable again the same command succeeds (so it was the
/// permission, not something else, that stopped it).
void TestCli::checkReadOnlyDirectory(bool asNobody)
{
    QFETCH(QStringList, args);
    QFETCH(QString, needle);
    QFETCH(quint64, solidAfter);

    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString ro = nativePath(dir.path(), "ro");
    const QString file = nativePath(ro, "p.vxt");
    QVERIFY(QDir(dir.path()).mkdir("ro"));
    QVERIFY(saveSample(file));
    const QByteArray roPath = QFile::encodeName(ro);
    const QByteArray filePath = QFile::encodeName(file);
    QVERIFY(::chmod(filePath.constData(), 0644) == 0);
    RunOptions options;
    if (asNobody) {
        // The temporary directory is root's and private: let nobody in, and
        // give it the project and its directory, as a user owns their own.
        QVERIFY(::chmod(QFile::encodeName(dir.path()).constData(), 0755) == 0);
        QVERIFY(::chown(roPath.constData(), kNobody, kNobody) == 0);
        QVERIFY(::chown(filePath.constData(), kNobody, kNobody) == 0);
        options.inChild = becomeNobody;
    }
    QVERIFY(::chmod(roPath.constData(), 0555) == 0);
    const auto restore = qScopeGuard([&] { ::chmod(roPath.constData(), 0755); });
    const auto before = snapshot(dir.path());

    const Run r = runCli(dir.path(), args, options);
    if (r.code == 97)
        QSKIP("cannot switch to user nobody here (no CAP_SETUID?)");
    VERIFY_USER_ERROR(r, needle.toUtf8());
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
    const std::optional<Project> intact = tryLoad(file);
    QVERIFY(intact.has_value());
    QVERIFY(*intact == sampleProject());

    // Control: the same command in a writable directory works.
    QVERIFY(::chmod(roPath.constData(), 0755) == 0);
    const Run ok = runCli(dir.path(), args, options);
    VERIFY_SUCCESS(ok);
    const QString written = nativePath(dir.path(), args[args.indexOf(args.filter(".vxt").first())]);
    const std::optional<Project> after = tryLoad(written);
    QVERIFY(after.has_value());
    QCOMPARE(tryLoad(file)->grid.tree().solidVoxelCount(), solidAfter);
    if (asNobody) {
        struct stat st {};
        QVERIFY(::stat(QFile::encodeName(written).constData(), &st) == 0);
        QCOMPARE(st.st_uid, kNobody); // it really ran as nobody
    }
}

// ---------------------------------------------------------------- known bugs

void TestCli::newWithUnstatableOutputPath_data()
{
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("needle");
    QTest::newRow("name too long") << QString(300, 'n') + ".vxt"
                                   << "File name too long";
    QTest::newRow("symlink loop") << "loop.vxt"
                                  << "already exists"; // the link itself is there
    // The realistic case: a directory the user may not search (as root the
    // command runs as nobody).
    QTest::newRow("parent not searchable") << "locked/x.vxt"
                                           << "Permission denied";
}

void TestCli::newWithUnstatableOutputPath()
{
    QFETCH(QString, name);
    QFETCH(QString, needle);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    RunOptions options;
    const QByteArray locked = QFile::encodeName(nativePath(dir.path(), "locked"));
    const auto restore = qScopeGuard([&] { ::chmod(locked.constData(), 0755); });
    if (name == "loop.vxt") {
        QVERIFY(QFile::link("loop.vxt", nativePath(dir.path(), name)));
    } else if (name.startsWith("locked/")) {
        QVERIFY(QDir(dir.path()).mkdir("locked"));
        if (::geteuid() == 0) {
            QVERIFY(::chmod(QFile::encodeName(dir.path()).constData(), 0755) == 0);
            QVERIFY(::chown(locked.constData(), kNobody, kNobody) == 0);
            options.inChild = becomeNobody;
        }
        QVERIFY(::chmod(locked.constData(), 0) == 0);
    }
    const auto before = snapshot(dir.path());
    const Run r = runCli(dir.path(), {"new", "--levels", "3", "--voxel-size", "1", "-o", name}, options);
    QVERIFY(r.finished);
    if (r.code == 97)
        QSKIP("cannot switch to user nobody here (no CAP_SETUID?)");
    // Regression: runNew once called the throwing std::filesystem::exists and
    // aborted (exit 134) on ENAMETOOLONG, ELOOP or EACCES.
    QVERIFY2(r.status == QProcess::NormalExit, qPrintable(r.describe()));
    VERIFY_USER_ERROR(r, needle.toUtf8());
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
}

void TestCli::editThroughSymlinkUpdatesTheTarget()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QVERIFY(QDir(dir.path()).mkdir("real"));
    const QString target = nativePath(dir.path(), "real/p.vxt");
    QVERIFY(saveSample(target));
    QVERIFY(QFile::link("real/p.vxt", nativePath(dir.path(), "link.vxt")));
    const quint64 before = sampleProject().grid.tree().solidVoxelCount();

    const Run r = runCli(dir.path(), {"fill-box", "0", "0", "0", "15", "15", "15", "link.vxt", "--json"});
    VERIFY_SUCCESS(r);
    QCOMPARE(rawUInt(r.out, "solid_voxels"), std::optional<quint64>(4096));
    QVERIFY(before != 4096);
    // Regression: the atomic save once renamed over the link itself.
    QCOMPARE(tryLoad(target)->grid.tree().solidVoxelCount(), quint64(4096));
    QVERIFY(QFileInfo(nativePath(dir.path(), "link.vxt")).isSymLink());
}

void TestCli::fileNameStartingWithADashAfterDoubleDash()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QVERIFY(saveSample(nativePath(dir.path(), "-scene.vxt")));
    const quint64 solid = sampleProject().grid.tree().solidVoxelCount();
    // Without "--" it reads as an option, and the message says what to do.
    const Run plain = runCli(dir.path(), {"info", "-scene.vxt"});
    VERIFY_USER_ERROR(plain, "goes after '--'");
    const Run r = runCli(dir.path(), {"info", "--json", "--", "-scene.vxt"});
    VERIFY_SUCCESS(r);
    QCOMPARE(rawUInt(r.out, "solid_voxels"), std::optional<quint64>(solid));
    // An edit and its output through "--" as well; "--" may come only once
    // as the marker: a second one is a file name.
    const Run edit = runCli(dir.path(), {"fill-box", "--json", "--", "0", "0", "0", "3", "3", "3", "-scene.vxt"});
    VERIFY_SUCCESS(edit);
    QVERIFY(tryLoad(nativePath(dir.path(), "-scene.vxt"))->grid.tree().isSolid(1, 1, 1));
    const Run twice = runCli(dir.path(), {"info", "--", "--"});
    VERIFY_USER_ERROR(twice, "--");
}

void TestCli::fileNameWithNewlineStillGivesOneLine()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Run r = runCli(dir.path(), {"info", "two\nlines.vxt"});
    QVERIFY2(r.finished && r.status == QProcess::NormalExit && r.code == 1, qPrintable(r.describe()));
    QVERIFY(r.out.isEmpty());
    QVERIFY(r.err.startsWith("voxtree: cannot open 'two"));
    // BUG (minor; every message that quotes a user-supplied name, e.g.
    // ProjectFile::load's "cannot open '...'"): names are quoted raw, so a
    // control character in a file name breaks the one-line-on-stderr
    // contract: stderr is "voxtree: cannot open 'two\nlines.vxt': No such
    // file or directory\n", two lines.
    QEXPECT_FAIL("", "BUG: a newline in a file name splits the error message over two lines", Abort);
    QCOMPARE(r.err.count('\n'), 1);
}

void TestCli::failedWriteToStdoutIsAnError_data()
{
    QTest::addColumn<QStringList>("args");
    QTest::newRow("info --json") << QStringList{"info", "p.vxt", "--json"};
    QTest::newRow("info") << QStringList{"info", "p.vxt"};
    QTest::newRow("--help") << QStringList{"--help"};
}

void TestCli::failedWriteToStdoutIsAnError()
{
    QFETCH(QStringList, args);
    if (!QFileInfo(QStringLiteral("/dev/full")).exists())
        QSKIP("needs /dev/full");
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QVERIFY(saveSample(nativePath(dir.path(), "p.vxt")));
    RunOptions full;
    full.stdoutFile = QStringLiteral("/dev/full");
    const Run r = runCli(dir.path(), args, full);
    QVERIFY2(r.finished && r.status == QProcess::NormalExit, qPrintable(r.describe()));
    // Regression: a failed write to stdout once still exited 0.
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.startsWith("voxtree: ") && r.err.count('\n') == 1, qPrintable(r.describe()));
}

// ------------------------------------------------ voxelize, raycast, ao

void TestCli::voxelizeMatchesTheCore_data()
{
    QTest::addColumn<QString>("mesh");
    QTest::addColumn<QString>("mode");
    QTest::addColumn<int>("resolution");
    for (const char* mode : {"conservative", "thin", "solid"})
        QTest::newRow(qPrintable(QString("bunny, %1").arg(mode))) << VOXTREE_BUNNY_OBJ << mode << 40;
    QTest::newRow("cube.obj, solid") << VOXTREE_TEST_DATA "/meshes/cube.obj"
                                     << "solid" << 7;
    QTest::newRow("cube_binary.stl, thin") << VOXTREE_TEST_DATA "/meshes/cube_binary.stl"
                                           << "thin" << 9;
}

// The CLI's voxels are the core's for the same mesh and settings, voxel for voxel.
void TestCli::voxelizeMatchesTheCore()
{
    QFETCH(QString, mesh);
    QFETCH(QString, mode);
    QFETCH(int, resolution);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Run r = runCli(dir.path(), {"voxelize", mesh, "-o", "v.vxt", "--resolution", QString::number(resolution),
                                      "--mode", mode, "--threads", "2", "--json"});
    VERIFY_SUCCESS(r);
    PARSE_JSON(j, r.out);
    QCOMPARE(j.value("mode").toString(), mode);

    Voxelizer::Options o;
    o.mode = Voxelizer::modeFromName(mode.toStdString());
    o.resolution = resolution;
    o.threads = 1;
    const Voxelizer::Result expected =
        Voxelizer::voxelize(MeshImporter::read(QFile::encodeName(mesh).toStdString()), o);
    QVERIFY(expected.grid.tree().solidVoxelCount() > 0);
    QCOMPARE(rawUInt(r.out, "solid_voxels"), std::optional<quint64>(expected.grid.tree().solidVoxelCount()));
    QCOMPARE(rawUInt(r.out, "bytes"), std::optional<quint64>(expected.grid.tree().bytes()));
    QString why;
    const std::optional<Project> written = tryLoad(nativePath(dir.path(), "v.vxt"), &why);
    QVERIFY2(written, qPrintable(why));
    QVERIFY(written->grid.frame() == expected.grid.frame());
    QVERIFY(written->grid.tree() == expected.grid.tree());
    QCOMPARE(QString::fromStdString(written->metadata.at("voxelize.mode")), mode);
    QVERIFY(!written->ao.has_value());
}

void TestCli::voxelizeBadMeshNamesTheFile_data()
{
    QTest::addColumn<QString>("mesh");
    QTest::addColumn<QString>("reason");
    QTest::newRow("missing") << "missing.obj"
                             << "";
    QTest::newRow("garbage obj") << "bad_garbage.obj"
                                 << "";
    QTest::newRow("NaN vertex") << "bad_nan.obj"
                                << "";
    QTest::newRow("truncated stl") << "bad_truncated.stl"
                                   << "truncated";
    QTest::newRow("empty ply") << "bad_empty.ply"
                               << "";
}

// A bad mesh: one error line naming the file, exit 1, and no output file
// (a new one is not created, an existing one is not touched even with --force).
void TestCli::voxelizeBadMeshNamesTheFile()
{
    QFETCH(QString, mesh);
    QFETCH(QString, reason);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString path = QStringLiteral(VOXTREE_TEST_DATA "/meshes/") + mesh;
    const auto before = snapshot(dir.path());
    const Run r = runCli(dir.path(), {"voxelize", path, "-o", "v.vxt", "--resolution", "16"});
    VERIFY_USER_ERROR(r, QFile::encodeName(path));
    QVERIFY2(r.err.contains(reason.toUtf8()), qPrintable(r.describe()));
    VERIFY_UNCHANGED(before, snapshot(dir.path()));

    QVERIFY(saveSample(nativePath(dir.path(), "v.vxt")));
    const auto withOld = snapshot(dir.path());
    const Run forced = runCli(dir.path(), {"voxelize", path, "-o", "v.vxt", "--resolution", "16", "--force"});
    VERIFY_USER_ERROR(forced, QFile::encodeName(path));
    VERIFY_UNCHANGED(withOld, snapshot(dir.path()));
}

// A box made with fill-box, hit along +x through the centre of one of its
// voxel rows: 0.5 m voxels at origin 0, box x 4..7 -> its -x face is x = 2 m.
void TestCli::raycastHitsAFilledBox()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    {
        const Run step = runCli(dir.path(), {"new", "--levels", "4", "--voxel-size", "0.5", "-o", "p.vxt"});
        VERIFY_SUCCESS(step);
    }
    {
        const Run step = runCli(dir.path(), {"fill-box", "4", "5", "6", "7", "8", "9", "p.vxt"});
        VERIFY_SUCCESS(step);
    }
    const auto before = snapshot(dir.path());

    const Run r = runCli(dir.path(), {"raycast", "p.vxt", "-1", "3.25", "3.75", "1", "0", "0", "--json"});
    VERIFY_SUCCESS(r);
    PARSE_JSON(j, r.out);
    QVERIFY(j.value("hit").toBool());
    const auto ints = [](const QJsonValue& v) {
        QList<int> out;
        for (const QJsonValue x : v.toArray())
            out << x.toInt(-999);
        return out;
    };
    QCOMPARE(ints(j.value("voxel")), (QList<int>{4, 6, 7}));
    QCOMPARE(ints(j.value("voxel_global")), (QList<int>{4, 6, 7}));
    QCOMPARE(ints(j.value("normal")), (QList<int>{-1, 0, 0}));
    QVERIFY(std::abs(j.value("distance").toDouble() - 3.0) < 1e-12);
    const QJsonArray point = j.value("point").toArray();
    QCOMPARE(point.size(), 3);
    QCOMPARE(point[0].toDouble(), 2.0);
    QCOMPARE(point[1].toDouble(), 3.25);
    QCOMPARE(point[2].toDouble(), 3.75);

    // Down from above (+y, entering the box's top face y = 4.5 m).
    const Run down = runCli(dir.path(), {"raycast", "p.vxt", "2.75", "7.9", "3.25", "0", "-2", "0", "--json"});
    VERIFY_SUCCESS(down);
    PARSE_JSON(jd, down.out);
    QVERIFY(jd.value("hit").toBool());
    QCOMPARE(ints(jd.value("voxel")), (QList<int>{5, 8, 6}));
    QCOMPARE(ints(jd.value("normal")), (QList<int>{0, 1, 0}));
    QVERIFY(std::abs(jd.value("distance").toDouble() - 3.4) < 1e-12);

    // Away from the box, and stopped short of it: no hit.
    const Run away = runCli(dir.path(), {"raycast", "p.vxt", "-1", "3.25", "3.75", "-1", "0", "0", "--json"});
    VERIFY_SUCCESS(away);
    PARSE_JSON(ja, away.out);
    QCOMPARE(ja.value("hit").toBool(true), false);
    const Run shortRay = runCli(
        dir.path(), {"raycast", "p.vxt", "-1", "3.25", "3.75", "1", "0", "0", "--max-distance", "2.99", "--json"});
    VERIFY_SUCCESS(shortRay);
    PARSE_JSON(js, shortRay.out);
    QCOMPARE(js.value("hit").toBool(true), false);
    const Run text = runCli(dir.path(), {"raycast", "p.vxt", "-1", "3.25", "3.75", "1", "0", "0"});
    VERIFY_SUCCESS(text);
    QVERIFY2(text.out.startsWith("hit voxel 4 6 7\n"), qPrintable(text.describe()));
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
}

/// The "ao" object of `info --json` output.
QJsonValue infoAo(const QString& dir, const QString& file)
{
    const Run r = runCli(dir, {"info", file, "--json"});
    QString why;
    const QJsonObject j = singleJsonObject(r.out, &why);
    return r.code == 0 && why.isEmpty() && j.contains("ao") ? j.value("ao") : QJsonValue(QJsonValue::Undefined);
}

// ao -o writes the project with the values the core computes, keeping
// everything else; info reports them; the input is untouched.
void TestCli::aoIsStoredAndReported()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString in = nativePath(dir.path(), "p.vxt");
    QVERIFY(saveSample(in));
    const QByteArray inBytes = readBytes(in);
    QCOMPARE(infoAo(dir.path(), "p.vxt"), QJsonValue(QJsonValue::Null));
    const Run textNone = runCli(dir.path(), {"info", "p.vxt"});
    VERIFY_SUCCESS(textNone);
    QVERIFY2(textNone.out.contains("ambient occ.  none\n"), qPrintable(textNone.describe()));

    const Run r = runCli(dir.path(), {"ao", "p.vxt", "--mode", "rays", "--rays", "16", "--distance", "4", "--seed", "7",
                                      "--threads", "2", "-o", "out.vxt", "--json"});
    VERIFY_SUCCESS(r);
    PARSE_JSON(j, r.out);
    QCOMPARE(j.value("output").toString(), QString("out.vxt"));
    QCOMPARE(readBytes(in), inBytes);

    AoSettings s;
    s.mode = AoMode::Rays;
    s.rays = 16;
    s.distance = 4.0;
    s.seed = 7;
    AmbientOcclusion expected(s);
    expected.compute(sampleProject().grid.tree());
    QVERIFY(expected.faceCount() > 0);
    QCOMPARE(rawUInt(r.out, "faces"), std::optional<quint64>(expected.faceCount()));
    QCOMPARE(j.value("mean_ao").toDouble(), expected.meanValue());

    QString why;
    const std::optional<Project> out = tryLoad(nativePath(dir.path(), "out.vxt"), &why);
    QVERIFY2(out, qPrintable(why));
    QVERIFY(out->grid == sampleProject().grid);
    QVERIFY(out->metadata == sampleProject().metadata);
    QVERIFY(out->ao.has_value());
    QVERIFY(*out->ao == expected);

    const QJsonValue info = infoAo(dir.path(), "out.vxt");
    QVERIFY2(info.isObject(), "info --json has no ao object");
    const QJsonObject ao = info.toObject();
    QCOMPARE(ao.value("mode").toString(), QString("rays"));
    QCOMPARE(ao.value("rays").toInt(), 16);
    QCOMPARE(ao.value("distance").toDouble(), 4.0);
    QCOMPARE(qint64(ao.value("faces").toDouble()), qint64(expected.faceCount()));
    QCOMPARE(ao.value("mean_ao").toDouble(), expected.meanValue());
    const Run text = runCli(dir.path(), {"info", "out.vxt"});
    VERIFY_SUCCESS(text);
    QVERIFY2(text.out.contains("ambient occ.  rays (16 rays, seed 7), distance 4 voxels, " +
                               QByteArray::number(qulonglong(expected.faceCount())) + " faces"),
             qPrintable(text.describe()));

    // Without -o nothing is written; over another existing file only with --force; over the input in place.
    const auto before = snapshot(dir.path());
    {
        const Run step = runCli(dir.path(), {"ao", "p.vxt", "--mode", "sky"});
        VERIFY_SUCCESS(step);
    }
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
    const Run exists = runCli(dir.path(), {"ao", "p.vxt", "-o", "out.vxt"});
    VERIFY_USER_ERROR(exists, "already exists");
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
    {
        const Run step = runCli(dir.path(), {"ao", "p.vxt", "--mode", "sky", "-o", "out.vxt", "--force"});
        VERIFY_SUCCESS(step);
    }
    QCOMPARE(infoAo(dir.path(), "out.vxt").toObject().value("mode").toString(), QString("sky"));
    {
        const Run step = runCli(dir.path(), {"ao", "out.vxt", "--mode", "cones", "--cones", "3", "-o", "out.vxt"});
        VERIFY_SUCCESS(step);
    }
    QCOMPARE(infoAo(dir.path(), "out.vxt").toObject().value("cones").toInt(), 3);
}

// fill-box and clear-box on a project with AO keep it equal to a fresh compute.
void TestCli::aoEditsKeepStoredAoCurrent()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QVERIFY(saveSample(nativePath(dir.path(), "p.vxt")));
    {
        const Run step = runCli(dir.path(), {"ao", "p.vxt", "--mode", "cones", "--distance", "5", "-o", "p.vxt"});
        VERIFY_SUCCESS(step);
    }
    {
        const Run step = runCli(dir.path(), {"fill-box", "8", "8", "8", "11", "12", "13", "p.vxt"});
        VERIFY_SUCCESS(step);
    }
    {
        const Run step = runCli(dir.path(), {"clear-box", "2", "2", "3", "3", "5", "4", "p.vxt"});
        VERIFY_SUCCESS(step);
    }
    QString why;
    const std::optional<Project> p = tryLoad(nativePath(dir.path(), "p.vxt"), &why);
    QVERIFY2(p, qPrintable(why));
    QVERIFY(p->grid.tree().isSolid(10, 10, 10));
    QVERIFY(!p->grid.tree().isSolid(2, 2, 3));
    QVERIFY(p->ao.has_value());
    AoSettings s;
    s.mode = AoMode::Cones;
    s.distance = 5.0;
    AmbientOcclusion fresh(s);
    fresh.compute(p->grid.tree());
    QVERIFY(*p->ao == fresh);
}

void TestCli::aoRefusesBadSettings_data()
{
    QTest::addColumn<QStringList>("options");
    QTest::addColumn<QString>("message");
    QTest::newRow("no rays") << QStringList{"--mode", "rays", "--rays", "0"} << "--rays must be between 1 and 65536";
    QTest::newRow("too many rays") << QStringList{"--rays", "65537"} << "--rays must be between 1 and 65536";
    QTest::newRow("too many cones") << QStringList{"--cones", "257"} << "--cones must be between 1 and 256";
    QTest::newRow("rays not a number") << QStringList{"--rays", "many"} << "--rays";
    QTest::newRow("negative distance") << QStringList{"--distance", "-1"} << "--distance must be positive";
    QTest::newRow("NaN distance") << QStringList{"--distance", "nan"} << "--distance";
    QTest::newRow("unknown mode") << QStringList{"--mode", "magic"} << "unknown ambient occlusion mode 'magic'";
    QTest::newRow("too many threads") << QStringList{"--threads", "5000"} << "--threads must be between 0 and 1024";
}

void TestCli::aoRefusesBadSettings()
{
    QFETCH(QStringList, options);
    QFETCH(QString, message);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QVERIFY(saveSample(nativePath(dir.path(), "p.vxt")));
    const auto before = snapshot(dir.path());
    const Run r = runCli(dir.path(), QStringList{"ao", "p.vxt", "-o", "out.vxt"} + options);
    VERIFY_USER_ERROR(r, message.toUtf8());
    VERIFY_UNCHANGED(before, snapshot(dir.path()));
}

QTEST_GUILESS_MAIN(TestCli)
#include "TestCli.moc"
