// Tests for voxtree/ProjectFile.h: exact round trips, atomic saves, and a
// clear error (never a crash) for every kind of damaged or hostile file.
#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Crc32.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <cstring>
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

/// sampleProject() with ambient occlusion of the given mode.
Project sampleProjectWithAo(AoMode mode = AoMode::Cones, int levels = 6)
{
    Project p = sampleProject(levels);
    AoSettings s;
    s.mode = mode;
    s.rays = 8;
    s.cones = 3;
    s.distance = 6.0;
    s.threads = 2;
    p.ao.emplace(s);
    p.ao->compute(p.grid.tree());
    return p;
}

std::uint64_t getU64(const std::vector<std::uint8_t>& b, std::size_t at)
{
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v |= std::uint64_t(b[at + std::size_t(i)]) << (8 * i);
    return v;
}

void putU64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v)
{
    for (int i = 0; i < 8; ++i)
        b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

/// Replaces the payload of the last section of an encoded file (ProjectFile
/// writes it last), keeping every size and checksum consistent, so only the
/// section decoder can object.
std::vector<std::uint8_t> withLastPayload(std::vector<std::uint8_t> b, const std::vector<std::uint8_t>& payload)
{
    const std::size_t count = b[12];
    const std::size_t entry = 32 + 32 * (count - 1);
    const std::size_t offset = std::size_t(getU64(b, entry + 8));
    b.resize(offset);
    b.insert(b.end(), payload.begin(), payload.end());
    putU64(b, entry + 16, payload.size());
    putU32(b, entry + 24, Crc32::of(payload));
    putU64(b, 16, b.size());
    fixHeaderCrc(b);
    return b;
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

    void roundTripWithAmbientOcclusion_data()
    {
        QTest::addColumn<int>("mode");
        for (AoMode m : {AoMode::Sky, AoMode::Rays, AoMode::Cones})
            QTest::newRow(modeName(m)) << int(m);
    }
    void roundTripWithAmbientOcclusion()
    {
        QFETCH(int, mode);
        const Project p = sampleProjectWithAo(AoMode(mode));
        QVERIFY(p.ao->faceCount() > 0);
        QTemporaryDir dir;
        const std::string path = dir.filePath("ao.vxt").toStdString();
        ProjectFile::save(path, p);
        const Project back = ProjectFile::load(path);
        QVERIFY(back.ao.has_value());
        QCOMPARE(back.ao->levels(), p.grid.levels());
        QVERIFY(std::ranges::equal(back.ao->faces(), p.ao->faces()));
        QCOMPARE(back.ao->meanValue(), p.ao->meanValue());
        QCOMPARE(int(back.ao->settings().mode), mode);
        QCOMPARE(back.ao->settings().distance, p.ao->settings().distance);
        QCOMPARE(back.ao->settings().threads, 0u); // not stored: a property of the machine, not of the values
        QVERIFY(back.grid.tree() == p.grid.tree());
        QVERIFY(back == p);
        QCOMPARE(ProjectFile::encode(back), ProjectFile::encode(p));
    }

    // Project::operator== sees the AO: presence, values and settings, but
    // not the thread count.
    void equalityIncludesAmbientOcclusion()
    {
        const Project with = sampleProjectWithAo();
        Project without = with;
        without.ao.reset();
        QVERIFY(!(with == without));
        QVERIFY(without == sampleProject(6));
        Project otherSettings = sampleProject(6);
        AoSettings s = with.ao->settings();
        s.cones = 4;
        otherSettings.ao.emplace(s);
        otherSettings.ao->compute(otherSettings.grid.tree());
        QVERIFY(!(with == otherSettings));
        Project otherThreads = sampleProject(6);
        s = with.ao->settings();
        s.threads = 1;
        otherThreads.ao.emplace(s);
        otherThreads.ao->compute(otherThreads.grid.tree());
        QVERIFY(with == otherThreads);
    }

    // A project without AO is written as before (three sections, no AOCC),
    // so readers that predate AOCC read it; it loads with ao empty.
    void projectWithoutAoHasNoAoSection()
    {
        const auto b = ProjectFile::encode(sampleProject());
        QCOMPARE(int(b[12]), 3);
        QVERIFY(std::search(b.begin(), b.end(), AmbientOcclusion::kSectionTag, AmbientOcclusion::kSectionTag + 4) ==
                b.end());
        QVERIFY(!ProjectFile::decode(b).ao.has_value());
        const auto withAo = ProjectFile::encode(sampleProjectWithAo());
        QCOMPARE(int(withAo[12]), 4);
        QCOMPARE(QByteArray(reinterpret_cast<const char*>(&withAo[32 + 3 * 32]), 4), QByteArray("AOCC"));
        QCOMPARE(int(withAo[32 + 3 * 32 + 4]), 0); // optional
        // An AOCC an older writer never wrote is skipped by the rule for
        // unknown optional sections: renamed, the file loads without AO.
        auto renamed = withAo;
        std::memcpy(&renamed[32 + 3 * 32], "XTRA", 4);
        fixHeaderCrc(renamed);
        const Project p = ProjectFile::decode(renamed);
        QVERIFY(!p.ao.has_value());
        QVERIFY(p.grid.tree() == sampleProject(6).grid.tree());
    }

    // AOCC version 1 cone values came from an older algorithm: such a file
    // loads without AO (to be computed again); version 1 sky and rays
    // values are still current and load as they are.
    void staleConeAoIsDropped_data()
    {
        QTest::addColumn<int>("mode");
        for (AoMode m : {AoMode::Sky, AoMode::Rays, AoMode::Cones})
            QTest::newRow(modeName(m)) << int(m);
    }
    void staleConeAoIsDropped()
    {
        QFETCH(int, mode);
        const Project p = sampleProjectWithAo(AoMode(mode));
        auto aocc = p.ao->encode();
        QCOMPARE(int(aocc[0]), 2); // the current version
        aocc[0] = 1;
        const Project back = ProjectFile::decode(withLastPayload(ProjectFile::encode(p), aocc));
        QVERIFY(back.grid.tree() == p.grid.tree());
        QCOMPARE(back.ao.has_value(), AoMode(mode) != AoMode::Cones);
        if (back.ao)
            QVERIFY(std::ranges::equal(back.ao->faces(), p.ao->faces()));
    }

    void corruptAoSectionIsAFormatError()
    {
        const Project p = sampleProjectWithAo();
        const auto good = ProjectFile::encode(p);
        const auto aocc = p.ao->encode();
        QVERIFY(decodeError(withLastPayload(good, aocc)).isEmpty()); // the helper itself keeps a file valid
        const auto expect = [&](const std::vector<std::uint8_t>& bytes, const QString& part) {
            const QString why = decodeError(bytes);
            QVERIFY2(why.contains("AOCC") && why.contains(part), qPrintable(why));
        };
        // Bad CRC: a value changed, checksums left alone.
        auto flipped = good;
        flipped[flipped.size() - 2] ^= 0x01;
        expect(flipped, "checksum");
        // Truncated: the section cut short (its checksum consistent), and cut inside its header.
        expect(withLastPayload(good, {aocc.begin(), aocc.end() - 4}), "face count");
        expect(withLastPayload(good, {aocc.begin(), aocc.begin() + 20}), "header");
        // The whole file cut inside AOCC: the file's size check says so first.
        QVERIFY(decodeError({good.begin(), good.end() - 3}).contains("truncated"));
        // Wrong face count: AO of other voxels (same levels), consistent in itself.
        Project other = sampleProject(6);
        other.grid.tree().fillBox({{40, 40, 40}, {50, 50, 50}});
        AmbientOcclusion otherAo(p.ao->settings());
        otherAo.compute(other.grid.tree());
        QVERIFY(otherAo.faceCount() != p.ao->faceCount());
        expect(withLastPayload(good, otherAo.encode()), "exposed faces");
        // AO of a tree with other levels.
        AmbientOcclusion smallAo(p.ao->settings());
        smallAo.compute(sampleProject(5).grid.tree());
        expect(withLastPayload(good, smallAo.encode()), "levels");
        // A value outside [0, 1].
        auto outOfRange = aocc;
        outOfRange[72 + 3] = 0x7F;
        expect(withLastPayload(good, outOfRange), "[0, 1]");
        // Loading names the file.
        QTemporaryDir dir;
        const QString path = dir.filePath("bad-ao.vxt");
        const auto bad = withLastPayload(good, otherAo.encode());
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(reinterpret_cast<const char*>(bad.data()), qint64(bad.size()));
        f.close();
        try {
            (void)ProjectFile::load(path.toStdString());
            QFAIL("load did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Format);
            QVERIFY2(QString(e.what()).contains(path) && QString(e.what()).contains("ambient occlusion"), e.what());
        }
    }

    // AO that no longer describes the voxels is refused before anything is
    // written: the previous file survives.
    void staleAoIsRefusedAtSave()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("stale.vxt");
        ProjectFile::save(path.toStdString(), sampleProjectWithAo());
        const QByteArray before = readAll(path);
        const auto expectRefused = [&](const Project& p, const QString& part) {
            try {
                (void)ProjectFile::encode(p);
                QFAIL("encode did not throw");
            } catch (const Error& e) {
                QCOMPARE(e.kind(), Error::Kind::InvalidArgument);
                QVERIFY2(QString(e.what()).contains(part), e.what());
            }
            try {
                ProjectFile::save(path.toStdString(), p);
                QFAIL("save did not throw");
            } catch (const Error& e) {
                QCOMPARE(e.kind(), Error::Kind::InvalidArgument);
                QVERIFY2(QString(e.what()).contains(path) && QString(e.what()).contains(part), e.what());
            }
            QCOMPARE(readAll(path), before);
        };
        Project edited = sampleProjectWithAo();
        edited.grid.tree().fillBox({{40, 40, 40}, {50, 50, 50}});
        expectRefused(edited, "other voxels");
        Project otherLevels = sampleProject(7);
        otherLevels.ao = sampleProjectWithAo().ao;
        expectRefused(otherLevels, "6 levels");
        Project never = sampleProject(6);
        never.ao.emplace();
        expectRefused(never, "never computed");
        // After update() the edited project saves again.
        const Box box{{40, 40, 40}, {50, 50, 50}};
        edited.ao->update(edited.grid.tree(), {&box, 1});
        ProjectFile::save(path.toStdString(), edited);
        QVERIFY(ProjectFile::load(path.toStdString()) == edited);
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
