// Tests for Octree::encode / Octree::decode (voxtree/Octree.h): exact round
// trips and rejection of every kind of malformed stream.
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <QTest>

#include <random>

using namespace voxtree;

namespace {

Octree randomTree(int levels, int voxels, std::uint64_t seed)
{
    Octree t(levels);
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::int64_t> c(0, t.size() - 1);
    for (int i = 0; i < voxels; ++i)
        t.setSolid(c(rng), c(rng), c(rng), true);
    if (t.size() >= 16) {
        t.fillBox({{0, 0, 0}, {t.size() / 2 - 1, t.size() / 4 - 1, t.size() / 8 - 1}});
        t.fillBox({{1, 2, 3}, {5, 9, 4}});
    }
    return t;
}

bool rejects(int levels, const std::vector<std::uint8_t>& data)
{
    try {
        (void)Octree::decode(levels, data);
    } catch (const Error& e) {
        return e.kind() == Error::Kind::Format;
    }
    return false;
}

} // namespace

class TestOctreeCodec : public QObject {
    Q_OBJECT

private slots:
    void roundTrip_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("voxels");
        for (int l : {1, 2, 3, 4, 8, 12, 21})
            for (int n : {0, 1, 5000})
                QTest::newRow(qPrintable(QString("levels %1, %2 voxels").arg(l).arg(n))) << l << n;
    }
    void roundTrip()
    {
        QFETCH(int, levels);
        QFETCH(int, voxels);
        const Octree t = randomTree(levels, voxels, std::uint64_t(levels * 31 + voxels));
        const std::vector<std::uint8_t> bytes = t.encode();
        const Octree back = Octree::decode(levels, bytes);
        QVERIFY(back == t);
        QCOMPARE(back.solidVoxelCount(), t.solidVoxelCount());
        QCOMPARE(back.nodesPerLevel(), t.nodesPerLevel());
        QCOMPARE(back.bytes(), t.bytes());
        QVERIFY(back.validate());
        QCOMPARE(back.encode(), bytes);
    }

    void fullGridRoundTrips()
    {
        Octree t(kMaxLevels);
        t.fillBox(t.bounds());
        const auto bytes = t.encode();
        QCOMPARE(bytes.size(), std::size_t(2));
        QVERIFY(Octree::decode(kMaxLevels, bytes) == t);
    }

    void malformedStreamsAreRejected()
    {
        const Octree t = randomTree(6, 300, 5);
        const auto good = t.encode();
        QVERIFY(!rejects(6, good));
        // Every truncation is refused.
        for (std::size_t n = 0; n < good.size(); ++n)
            QVERIFY(rejects(6, std::vector<std::uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(n))));
        // Trailing bytes are refused.
        auto longer = good;
        longer.push_back(0);
        QVERIFY(rejects(6, longer));
        // The same data read with more or fewer levels is either refused or a valid tree.
        for (int l : {1, 2, 3, 5, 7, 21}) {
            try {
                QVERIFY(Octree::decode(l, good).validate());
            } catch (const Error& e) {
                QCOMPARE(e.kind(), Error::Kind::Format);
            }
        }
    }

    void nonCanonicalNodesAreRejected_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<QByteArray>("data");
        // Root of a 3-level tree: child mask, full mask, then bricks.
        QTest::newRow("child and full overlap") << 3 << QByteArray("\x01\x01", 2);
        QTest::newRow("empty brick") << 3
                                     << QByteArray("\x01\x00"
                                                   "\x00\x00\x00\x00\x00\x00\x00\x00",
                                                   10);
        QTest::newRow("full brick") << 3
                                    << QByteArray("\x01\x00"
                                                  "\xff\xff\xff\xff\xff\xff\xff\xff",
                                                  10);
        QTest::newRow("empty inner record") << 4
                                            << QByteArray("\x01\x00"
                                                          "\x00\x00",
                                                          4);
        QTest::newRow("full inner record") << 4
                                           << QByteArray("\x01\x00"
                                                         "\x00\xff",
                                                         4);
        QTest::newRow("full node outside a 2-level grid") << 2 << QByteArray("\x00\x02", 2);
        QTest::newRow("brick outside a 2-level grid") << 2
                                                      << QByteArray("\x02\x00"
                                                                    "\x01\x00\x00\x00\x00\x00\x00\x00",
                                                                    10);
        QTest::newRow("voxel outside a 1-level grid") << 1
                                                      << QByteArray("\x01\x00"
                                                                    "\x04\x00\x00\x00\x00\x00\x00\x00",
                                                                    10);
        QTest::newRow("full root of a 1-level grid") << 1 << QByteArray("\x00\xff", 2);
    }
    void nonCanonicalNodesAreRejected()
    {
        QFETCH(int, levels);
        QFETCH(QByteArray, data);
        QVERIFY(rejects(levels, std::vector<std::uint8_t>(data.begin(), data.end())));
    }

    // A stream of many tiny records must not allocate more than a small
    // multiple of its size: decoding N bytes yields at most N/2 stored nodes.
    void allocationIsBoundedBySize()
    {
        const Octree t = randomTree(21, 20000, 9);
        const auto bytes = t.encode();
        const Octree back = Octree::decode(21, bytes);
        QVERIFY(back.bytes() <= bytes.size() * 4 + 8);
    }
};

QTEST_APPLESS_MAIN(TestOctreeCodec)
#include "TestOctreeCodec.moc"
