// Tests voxtree/MeshImporter.h (and voxtree/ImportReport.h): every format,
// precision, topology and degenerate counts, scenes with transforms, and bad
// files from the wild, each refused with its own one-line message.
#include <voxtree/Error.h>
#include <voxtree/MeshImporter.h>

#include <QTemporaryDir>
#include <QtTest>

#include <glm/gtc/matrix_transform.hpp>

#include <fstream>
#include <random>

using namespace voxtree;

namespace {

std::filesystem::path data(const char* name)
{
    return std::filesystem::path(VOXTREE_TEST_DATA) / "meshes" / name;
}

std::vector<char> slurp(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::filesystem::path& p, const std::vector<char>& bytes)
{
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

} // namespace

class TestMeshImporter : public QObject {
    Q_OBJECT

private slots:
    void readsEveryFormat_data()
    {
        QTest::addColumn<QString>("file");
        QTest::addColumn<QString>("format");
        QTest::addColumn<int>("polygons");
        QTest::addColumn<bool>("exact");
        QTest::newRow("obj quads") << "cube.obj"
                                   << "obj" << 6 << true;
        QTest::newRow("off") << "cube.off"
                             << "off-ascii" << 0 << true;
        QTest::newRow("stl ascii") << "cube_ascii.stl"
                                   << "stl-ascii" << 0 << true;
        QTest::newRow("stl binary") << "cube_binary.stl"
                                    << "stl-binary" << 0 << true;
        QTest::newRow("ply ascii quads") << "cube_ascii.ply"
                                         << "ply-ascii" << 6 << true;
        QTest::newRow("ply binary le") << "cube_binary.ply"
                                       << "ply-binary" << 0 << true;
        QTest::newRow("ply binary be double") << "cube_binary_be.ply"
                                              << "ply-binary" << 0 << true;
    }
    void readsEveryFormat()
    {
        QFETCH(QString, file);
        QFETCH(QString, format);
        QFETCH(int, polygons);
        QFETCH(bool, exact);
        ImportReport r;
        const TriangleMesh m = MeshImporter::read(data(file.toUtf8().constData()), &r);
        QCOMPARE(QString::fromStdString(r.format), format);
        QCOMPARE(m.triangles().size(), std::size_t(12));
        QCOMPARE(r.triangles, std::uint64_t(12));
        QCOMPARE(r.vertices, std::uint64_t(8));
        QCOMPARE(r.polygonsTriangulated, std::uint64_t(polygons));
        QCOMPARE(r.degenerateTriangles, std::uint64_t(0));
        QCOMPARE(r.positionsExact, exact);
        QVERIFY(r.watertight());
        QVERIFY(r.topology.consistentlyOriented());
        QCOMPARE(r.topology.edges, std::uint64_t(18));
        QCOMPARE(r.bounds.min, glm::dvec3(0.0));
        QCOMPARE(r.bounds.max, glm::dvec3(1.0));
        QCOMPARE(m.signedVolume(), 1.0); // outward normals survive the reader
    }

    void keepsDoublePrecision_data()
    {
        QTest::addColumn<QString>("file");
        QTest::addColumn<double>("x");
        QTest::newRow("obj") << "far.obj" << 1e6 + 0.001;
        QTest::newRow("off") << "far.off" << 1e6 + 0.001;
        QTest::newRow("ply ascii") << "far_ascii.ply" << 1e6 + 0.001;
        QTest::newRow("ply binary") << "far_binary.ply" << 1e6 + 0.001;
        QTest::newRow("om") << "far_cube.om" << 1e6 + 0.001;
        QTest::newRow("stl ascii") << "far_ascii.stl" << 1e6 + 0.001;
    }
    void keepsDoublePrecision()
    {
        // OpenMesh hands these over as floats (1e6 + 0.001 -> 1e6); the
        // importer must restore the file's doubles.
        QFETCH(QString, file);
        QFETCH(double, x);
        ImportReport r;
        const TriangleMesh m = MeshImporter::read(data(file.toUtf8().constData()), &r);
        QVERIFY(r.positionsExact);
        QCOMPARE(r.bounds.min.x, x);
        QCOMPARE(r.bounds.max.x, x + 1.0);
        if (file != "far_cube.om") {
            QCOMPARE(r.bounds.min.y, 2e6 + 0.002);
            QCOMPARE(r.bounds.min.z, -1e6 - 0.003);
        }
        QVERIFY(std::abs(m.signedVolume() - 1.0) < 1e-6);
    }

    void asciiStlWeldedBelowFloatPrecisionIsNotExact()
    {
        // 1e6 + 0.001 and 1e6 + 0.002 are one float: OpenMesh welds the two
        // corners, so no single double is right for the vertex it keeps.
        QTemporaryDir dir;
        const auto path = std::filesystem::path(dir.path().toStdString()) / "welded.stl";
        std::ofstream(path) << "solid w\n facet normal 0 0 1\n  outer loop\n"
                               "   vertex 1000000.001 0 0\n   vertex 1000001 0 0\n   vertex 1000000 1 0\n"
                               "  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n"
                               "   vertex 1000000.002 0 0\n   vertex 1000000 1 0\n   vertex 1000000 0 1\n"
                               "  endloop\n endfacet\nendsolid w\n";
        ImportReport r;
        const TriangleMesh m = MeshImporter::read(path, &r);
        QCOMPARE(r.vertices, std::uint64_t(4));
        QVERIFY(!r.positionsExact);
        QCOMPARE(m.bounds().min.x, double(float(1e6 + 0.001)));
    }

    void splitsConcavePolygons()
    {
        // Its two L faces start at a corner from which a fan leaves the L:
        // only ear clipping keeps the surface (14) and the winding right.
        ImportReport r;
        const TriangleMesh m = MeshImporter::read(data("concave_prism.obj"), &r);
        QCOMPARE(r.polygonsTriangulated, std::uint64_t(8));
        QCOMPARE(r.concavePolygons, std::uint64_t(2));
        QCOMPARE(r.irregularPolygons, std::uint64_t(0));
        QCOMPARE(r.triangles, std::uint64_t(2 * 4 + 6 * 2));
        QCOMPARE(r.degenerateTriangles, std::uint64_t(0));
        QVERIFY(std::abs(m.area() - 14.0) < 1e-12);
        QVERIFY(std::abs(m.signedVolume() - 3.0) < 1e-12);
        QVERIFY(r.watertight());
        QVERIFY(r.topology.consistentlyOriented());
        // Every triangle of the L faces lies inside the L: none covers the notch.
        for (const TriangleMesh::Triangle& t : m.triangles()) {
            const glm::dvec3 c = (m.vertices()[t[0]] + m.vertices()[t[1]] + m.vertices()[t[2]]) / 3.0;
            QVERIFY2(!(c.x > 1.0 && c.y > 1.0), "a triangle covers the L's notch");
        }
    }

    void reportsTopology()
    {
        ImportReport open;
        MeshImporter::read(data("open_box.obj"), &open);
        QCOMPARE(open.triangles, std::uint64_t(10));
        QCOMPARE(open.topology.boundaryEdges, std::uint64_t(4));
        QCOMPARE(open.topology.nonManifoldEdges, std::uint64_t(0));
        QVERIFY(!open.watertight());

        ImportReport fan;
        MeshImporter::read(data("nonmanifold.obj"), &fan);
        QCOMPARE(fan.triangles, std::uint64_t(3));
        QCOMPARE(fan.topology.nonManifoldEdges, std::uint64_t(1));
        QCOMPARE(fan.topology.boundaryEdges, std::uint64_t(6));
        QVERIFY(!fan.watertight());
    }

    void countsAndDropsDegenerateTriangles()
    {
        ImportReport r;
        const TriangleMesh m = MeshImporter::read(data("degenerate.obj"), &r);
        QCOMPARE(r.triangles, std::uint64_t(12));
        QCOMPARE(r.degenerateTriangles, std::uint64_t(2)); // repeated vertex, collinear
        QCOMPARE(m.triangles().size(), std::size_t(12));
        QVERIFY(r.watertight()); // the dropped ones do not spoil the cube
    }

    void buildsScenesWithTransforms()
    {
        // A cube moved by (10, 0, 0) and a mirrored, doubled cube: mirroring
        // must flip the triangles so the volume stays positive.
        std::vector<MeshImporter::Source> sources{
            {data("cube.obj"), glm::translate(glm::dmat4(1.0), glm::dvec3(10, 0, 0))},
            {data("cube_binary.stl"), glm::scale(glm::dmat4(1.0), glm::dvec3(-2, 2, 2))},
        };
        std::vector<ImportReport> reports;
        const TriangleMesh scene = MeshImporter::readScene(sources, &reports);
        QCOMPARE(reports.size(), std::size_t(2));
        QCOMPARE(scene.triangles().size(), std::size_t(24));
        QCOMPARE(reports[0].bounds.min, glm::dvec3(10, 0, 0));
        QCOMPARE(reports[1].bounds.min, glm::dvec3(-2, 0, 0));
        QCOMPARE(scene.bounds().min, glm::dvec3(-2, 0, 0));
        QCOMPARE(scene.bounds().max, glm::dvec3(11, 2, 2));
        QCOMPARE(scene.signedVolume(), 9.0);
        QVERIFY(scene.topology().consistentlyOriented());
    }

    void refusesNonAffineTransforms()
    {
        glm::dmat4 m(1.0);
        m[0][3] = 0.5; // a perspective row
        QVERIFY_THROWS_EXCEPTION(Error, MeshImporter::read(data("cube.obj"), nullptr, m));
    }

    void rejectsBadFiles_data()
    {
        QTest::addColumn<QString>("file");
        QTest::addColumn<QString>("reason");
        QTest::newRow("empty obj") << "bad_empty.obj"
                                   << "is empty";
        QTest::newRow("empty stl") << "bad_empty.stl"
                                   << "is empty";
        QTest::newRow("empty ply") << "bad_empty.ply"
                                   << "is empty";
        QTest::newRow("truncated binary stl") << "bad_truncated.stl"
                                              << "header promises 12 triangles";
        QTest::newRow("absurd stl count") << "bad_absurd_count.stl"
                                          << "promises 4294967295 triangles";
        QTest::newRow("absurd ply count") << "bad_absurd.ply"
                                          << "header promises 4000000000 vertex, 1 face";
        QTest::newRow("huge ply count") << "bad_huge.ply"
                                        << "invalid count";
        QTest::newRow("absurd off count") << "bad_absurd.off"
                                          << "promises 2000000000 vertices and 1 faces";
        QTest::newRow("off counts on the keyword's line") << "bad_same_line.off"
                                                          << "has its counts on the OFF keyword's line ('3 1 0')";
        QTest::newRow("truncated binary ply") << "bad_truncated.ply"
                                              << "";
        QTest::newRow("ply without end_header") << "bad_no_end_header.ply"
                                                << "end_header";
        QTest::newRow("ply version out of float range") << "bad_version.ply"
                                                        << "PLY format version '1e39' is not 1.0";
        QTest::newRow("ply element without properties") << "bad_twice.ply"
                                                        << "PLY element 'vertex' declares 200000000 items but no "
                                                           "properties";
        QTest::newRow("ply element declared twice") << "bad_duplicate.ply"
                                                    << "PLY header declares the element 'vertex' twice";
        QTest::newRow("utf-16 with bom") << "bad_utf16.obj"
                                         << "UTF-16";
        QTest::newRow("utf-16 without bom") << "bad_utf16_nobom.obj"
                                            << "NUL bytes";
        QTest::newRow("nan obj") << "bad_nan.obj"
                                 << "vertex 7 (line 8) is not finite";
        QTest::newRow("off header comment") << "bad_comment.off"
                                            << "comments inside its OFF header";
        QTest::newRow("inf off") << "bad_inf.off"
                                 << "vertex 2 is not finite";
        QTest::newRow("nan binary stl") << "bad_nan_binary.stl"
                                        << "non-finite vertex coordinate (vertex 2)";
        QTest::newRow("inf binary ply") << "bad_nan_binary.ply"
                                        << "vertex 3 is not finite";
        QTest::newRow("points only") << "bad_points.obj"
                                     << "no triangles";
        QTest::newRow("lines only") << "bad_lines.obj"
                                    << "no triangles";
        QTest::newRow("bad index") << "bad_index.obj"
                                   << "refers to vertex 99";
        QTest::newRow("face reference without vertex index") << "bad_face_reference.obj"
                                                             << "face 2 (line 11) has a vertex reference without a "
                                                                "vertex index: '/1'";
        QTest::newRow("garbage obj") << "bad_garbage.obj"
                                     << "NUL bytes";
        QTest::newRow("garbage stl") << "bad_garbage.stl"
                                     << "header promises 1334220240 triangles";
        QTest::newRow("garbage off") << "bad_garbage.off"
                                     << "OFF keyword";
        QTest::newRow("garbage ply") << "bad_garbage.ply"
                                     << "";
        QTest::newRow("garbage om") << "bad_garbage.om"
                                    << "";
        QTest::newRow("absurd om") << "bad_absurd.om"
                                   << "header promises 4294967280 vertices";
        QTest::newRow("missing") << "no_such_file.obj"
                                 << "no such file";
        QTest::newRow("unsupported") << "README.md"
                                     << "unsupported mesh format '.md'";
    }
    void rejectsBadFiles()
    {
        QFETCH(QString, file);
        QFETCH(QString, reason);
        try {
            MeshImporter::read(data(file.toUtf8().constData()));
            QFAIL("no error");
        } catch (const Error& e) {
            const QString what = QString::fromUtf8(e.what());
            QVERIFY2(what.startsWith("'") && what.contains(file), qPrintable(what));
            QVERIFY2(what.contains(reason), qPrintable(what));
            QVERIFY2(!what.contains('\n'), qPrintable(what));
        }
    }

    void survivesCorruptedCopies_data()
    {
        QTest::addColumn<QString>("file");
        for (const char* f : {"cube.obj", "cube.off", "cube_ascii.stl", "cube_binary.stl", "cube_ascii.ply",
                              "cube_binary.ply", "cube_binary_be.ply", "far_cube.om"})
            QTest::newRow(f) << f;
    }
    void survivesCorruptedCopies()
    {
        // Truncations at every length and random byte damage: each copy
        // either imports or throws voxtree::Error; nothing crashes or hangs.
        QFETCH(QString, file);
        const std::filesystem::path src = data(file.toUtf8().constData());
        const std::vector<char> bytes = slurp(src);
        QTemporaryDir dir;
        const std::filesystem::path copy = std::filesystem::path(dir.path().toStdString()) / src.filename();
        std::mt19937 rng(7);
        int errors = 0, reads = 0;
        for (int trial = 0; trial < 200; ++trial) {
            std::vector<char> b = bytes;
            if (trial < 100) {
                b.resize(std::size_t(rng() % bytes.size()));
            } else {
                for (int k = 0; k < 1 + trial % 8; ++k)
                    b[rng() % b.size()] = char(rng());
            }
            spit(copy, b);
            try {
                ImportReport r;
                MeshImporter::read(copy, &r);
                ++reads;
                QVERIFY(r.triangles > 0);
            } catch (const Error&) {
                ++errors;
            }
        }
        QCOMPARE(errors + reads, 200);
        QVERIFY(errors > 0);
    }

    void reportsProgressAndCancels_data()
    {
        QTest::addColumn<QString>("suffix");
        QTest::newRow("off (counts in the header)") << ".off";
        QTest::newRow("obj (counts from the pre-check)") << ".obj";
    }
    void reportsProgressAndCancels()
    {
        // A 150 x 150 grid of quads: 22,801 vertices, 22,500 faces, enough
        // for the reader to report on its way.
        QFETCH(QString, suffix);
        QTemporaryDir dir;
        const std::filesystem::path file =
            std::filesystem::path(dir.path().toStdString()) / ("grid" + suffix.toStdString());
        constexpr int n = 150;
        {
            std::ofstream out(file);
            const bool off = suffix == ".off";
            if (off)
                out << "OFF\n" << (n + 1) * (n + 1) << " " << n * n << " 0\n";
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i)
                    out << (off ? "" : "v ") << i << " " << j << " " << ((i * 7 + j * 3) % 5) << "\n";
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
                    if (off)
                        out << "4 " << a << " " << b << " " << c << " " << d << "\n";
                    else
                        out << "f " << a + 1 << " " << b + 1 << " " << c + 1 << " " << d + 1 << "\n";
                }
        }
        std::vector<double> seen;
        const TriangleMesh mesh = MeshImporter::read(file, nullptr, glm::dmat4(1.0), [&](double f) {
            seen.push_back(f);
            return true;
        });
        QCOMPARE(mesh.triangles().size(), std::size_t(2 * n * n));
        QVERIFY(seen.size() >= 4);
        QCOMPARE(seen.front(), 0.0);
        QCOMPARE(seen.back(), 1.0);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));
        const auto midway = std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0.2 && f < 0.85; });
        QVERIFY2(midway >= 2, "no progress reported while OpenMesh reads");

        // Cancel in the middle of the read: Error(Cancelled), not a format error.
        int calls = 0;
        try {
            MeshImporter::read(file, nullptr, glm::dmat4(1.0), [&](double f) {
                ++calls;
                return !(f > 0.2 && f < 0.85);
            });
            QFAIL("not cancelled");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Cancelled);
        }
        QVERIFY(calls < int(seen.size())); // stopped early
    }
};

QTEST_GUILESS_MAIN(TestMeshImporter)
#include "TestMeshImporter.moc"
