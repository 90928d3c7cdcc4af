// Tests for voxtree/ProjectFile.h: exact round trips, atomic saves, and a
// clear error (never a crash) for every kind of damaged or hostile file.
#include <voxtree/Crc32.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <random>

using namespace voxtree;

namespace {

Project sampleProject(int levels = 7)
{
    Project p{VoxelGrid(levels, GridFrame::snapped(1e-3, {1e6, -1e6, 0.25})), {}};
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::int64_t> c(0, p.grid.tree().size() - 1);
    for (int i = 0; i < 500; ++i)
        p.grid.tree().setSolid(c(rng), c(rng), c(rng), true);
    p.grid.tree().fillBox(intersect({{0, 0, 0}, {15, 15, 31}}, p.grid.tree().bounds()));
    p.metadata["camera"] = "1 2 3";
    p.metadata["source mesh"] = "bunny.obj";
    p.metadata["empty"] = "";
    return p;
}

void putU32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

/// Recomputes the header checksum after a deliberate header edit.
void fixHeaderCrc(std::vector<std::uint8_t>& b)
{
    std::uint32_t count = 0;
    for (int i = 0; i < 4; ++i)
        count |= std::uint32_t(b[12 + std::size_t(i)]) << (8 * i);
    Crc32 crc;
    crc.update(std::span(b).first(24));
    crc.update(std::span(b).subspan(32, std::min<std::size_t>(count * 32, b.size() - 32)));
    putU32(b, 24, crc.value());
}

QString decodeError(const std::vector<std::uint8_t>& bytes)
{
    try {
        (void)ProjectFile::decode(bytes);
    } catch (const Error& e) {
        return e.kind() == Error::Kind::Format ? QString(e.what()) : QString("wrong kind: ") + e.what();
    }
    return {};
}

QByteArray readAll(const QString& path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

} // namespace

class TestProjectFile : public QObject {
    Q_OBJECT

private slots:
    void roundTripIsExact_data()
    {
        QTest::addColumn<int>("levels");
        for (int l : {1, 3, 7, 12, 21})
            QTest::newRow(qPrintable(QString::number(l))) << l;
    }
    void roundTripIsExact()
    {
        QFETCH(int, levels);
        const Project p = sampleProject(levels);
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.vxt").toStdString();
        ProjectFile::save(path, p);
        const Project back = ProjectFile::load(path);
        QVERIFY(back.grid.tree() == p.grid.tree());
        QCOMPARE(back.grid.frame().voxelSize(), p.grid.frame().voxelSize());
        QCOMPARE(back.grid.frame().origin(), p.grid.frame().origin());
        QVERIFY(back.metadata == p.metadata);
        QVERIFY(back == p);
    }

    void everyTruncationIsRefused()
    {
        const auto good = ProjectFile::encode(sampleProject());
        for (std::size_t n = 0; n < good.size(); ++n) {
            const QString why = decodeError(std::vector<std::uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(n)));
            QVERIFY2(!why.isEmpty() && !why.startsWith("wrong kind"), qPrintable(QString::number(n)));
        }
        QVERIFY(decodeError({}).contains("empty"));
        QVERIFY(decodeError(std::vector<std::uint8_t>(good.begin(), good.end() - 1)).contains("truncated"));
    }

    void everyFlippedByteIsRefused()
    {
        const auto good = ProjectFile::encode(sampleProject(5));
        QVERIFY(decodeError(good).isEmpty());
        for (std::size_t i = 0; i < good.size(); ++i)
            for (std::uint8_t bit : {std::uint8_t(1), std::uint8_t(0x80)}) {
                auto bad = good;
                bad[i] ^= bit;
                QVERIFY2(!decodeError(bad).isEmpty(), qPrintable(QString("byte %1").arg(i)));
            }
    }

    void futureVersionSaysSo()
    {
        auto b = ProjectFile::encode(sampleProject());
        putU32(b, 8, ProjectFile::kVersion + 1);
        fixHeaderCrc(b);
        const QString why = decodeError(b);
        QVERIFY2(why.contains("version 2") && why.contains("update Voxtree"), qPrintable(why));
    }

    void notAProject()
    {
        const std::string text = "solid cube\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n";
        QVERIFY(decodeError(std::vector<std::uint8_t>(text.begin(), text.end())).contains("not a Voxtree project"));
        std::vector<std::uint8_t> zeros(4096, 0);
        QVERIFY(decodeError(zeros).contains("not a Voxtree project"));
    }

    // Hostile headers: a table claiming sections beyond the file, sections that
    // overlap, and a metadata count no file could hold. All refused before
    // anything big is allocated.
    void hostileLayouts()
    {
        const auto good = ProjectFile::encode(sampleProject());
        {
            auto b = good;
            putU32(b, 12, 0xFFFFFFFFu);
            fixHeaderCrc(b);
            QVERIFY(decodeError(b).contains("sections"));
        }
        {
            auto b = good;
            // Section 1 (TREE) length -> huge.
            for (int i = 0; i < 8; ++i)
                b[32 + 32 + 16 + std::size_t(i)] = 0xFF;
            fixHeaderCrc(b);
            QVERIFY(decodeError(b).contains("outside the file"));
        }
        {
            auto b = good;
            // Section 2 (META) offset -> section 1's offset.
            for (int i = 0; i < 8; ++i)
                b[32 + 64 + 8 + std::size_t(i)] = b[32 + 32 + 8 + std::size_t(i)];
            fixHeaderCrc(b);
            QVERIFY(decodeError(b).contains("overlap"));
        }
        {
            // A metadata section claiming 4 billion entries, with a valid checksum.
            Project p = sampleProject();
            p.metadata.clear();
            auto b = ProjectFile::encode(p);
            std::uint64_t metaOffset = 0;
            for (int i = 0; i < 8; ++i)
                metaOffset |= std::uint64_t(b[32 + 64 + 8 + std::size_t(i)]) << (8 * i);
            putU32(b, std::size_t(metaOffset), 0xFFFFFFFFu);
            putU32(b, 32 + 64 + 24, Crc32::of(std::span(b).subspan(std::size_t(metaOffset), 4)));
            fixHeaderCrc(b);
            QVERIFY(decodeError(b).contains("claims 4294967295 entries"));
        }
    }

    void unknownSections()
    {
        auto b = ProjectFile::encode(sampleProject());
        // Rename META to an unknown optional tag: the file still loads, without metadata.
        std::memcpy(&b[32 + 64], "XTRA", 4);
        fixHeaderCrc(b);
        const Project p = ProjectFile::decode(b);
        QVERIFY(p.metadata.empty());
        QVERIFY(p.grid.tree() == sampleProject().grid.tree());
        // Marked required, it is refused with a reason.
        putU32(b, 32 + 64 + 4, 1);
        fixHeaderCrc(b);
        QVERIFY(decodeError(b).contains("newer Voxtree"));
    }

    void loadErrorsNameTheFile()
    {
        QTemporaryDir dir;
        const auto expectError = [&](const QString& path, const QString& part) {
            try {
                (void)ProjectFile::load(path.toStdString());
                QFAIL("load did not throw");
            } catch (const Error& e) {
                QVERIFY2(QString(e.what()).contains(path) && QString(e.what()).contains(part), e.what());
            }
        };
        expectError(dir.filePath("missing.vxt"), "No such file");
        expectError(dir.path(), "directory");
        QFile empty(dir.filePath("empty.vxt"));
        QVERIFY(empty.open(QIODevice::WriteOnly));
        empty.close();
        expectError(dir.filePath("empty.vxt"), "empty");
        const auto good = ProjectFile::encode(sampleProject());
        QFile cut(dir.filePath("cut.vxt"));
        QVERIFY(cut.open(QIODevice::WriteOnly));
        cut.write(reinterpret_cast<const char*>(good.data()), qint64(good.size() / 2));
        cut.close();
        expectError(dir.filePath("cut.vxt"), "truncated");
    }

    void failedSaveKeepsThePreviousFile()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("keep.vxt");
        ProjectFile::save(path.toStdString(), sampleProject());
        const QByteArray before = readAll(path);
        Project other = sampleProject();
        other.grid.tree().clear();
        int calls = 0;
        QVERIFY_THROWS_EXCEPTION(Error,
                                 ProjectFile::save(path.toStdString(), other, [&](double) { return ++calls < 2; }));
        QCOMPARE(readAll(path), before);
        QVERIFY(ProjectFile::load(path.toStdString()) == sampleProject());
    }

    void progressIsReportedAndCancels()
    {
        QTemporaryDir dir;
        const std::string path = dir.filePath("big.vxt").toStdString();
        Project p{VoxelGrid(12, GridFrame(0.01, {})), {}};
        std::mt19937_64 rng(1);
        std::uniform_int_distribution<std::int64_t> c(0, 4095);
        Octree::Cursor cur;
        for (int i = 0; i < 1500000; ++i)
            p.grid.tree().setSolid(cur, c(rng), c(rng), c(rng), true);
        ProjectFile::save(path, p);
        std::vector<double> seen;
        const Project back = ProjectFile::load(path, [&](double f) {
            seen.push_back(f);
            return true;
        });
        QVERIFY(back == p);
        QVERIFY(seen.size() >= 2);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));
        QCOMPARE(seen.back(), 1.0);
        try {
            (void)ProjectFile::load(path, [](double f) { return f < 0.2; });
            QFAIL("cancelled load did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Cancelled);
        }
    }
};

QTEST_APPLESS_MAIN(TestProjectFile)
#include "TestProjectFile.moc"
