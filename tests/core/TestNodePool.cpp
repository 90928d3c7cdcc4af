// Tests for voxtree/NodePool.h: block reuse per size class, live counts.
#include <voxtree/NodePool.h>

#include <QTest>

#include <set>

using namespace voxtree;

class TestNodePool : public QObject {
    Q_OBJECT

private slots:
    void freedBlocksAreReusedBySize()
    {
        NodePool p;
        const std::uint32_t a = p.allocate(3);
        const std::uint32_t b = p.allocate(5);
        QCOMPARE(p.liveWords(), std::size_t(8));
        p.release(a, 3);
        QCOMPARE(p.liveWords(), std::size_t(5));
        QVERIFY(p.allocate(4) != a); // a different size class does not take it
        QCOMPARE(p.allocate(3), a);
        p.release(b, 5);
        QCOMPARE(p.allocate(5), b);
    }

    void blocksNeverOverlap()
    {
        NodePool p;
        std::vector<std::pair<std::uint32_t, unsigned>> live;
        for (unsigned round = 0; round < 2000; ++round) {
            const unsigned n = 1 + round % NodePool::kMaxBlock;
            const std::uint32_t at = p.allocate(n);
            for (unsigned i = 0; i < n; ++i)
                p[at + i] = (std::uint64_t(at) << 8) | i;
            live.push_back({at, n});
            if (round % 3 == 0) {
                p.release(live[round / 2].first, live[round / 2].second);
                live[round / 2].second = 0;
            }
        }
        std::size_t words = 0;
        std::set<std::uint32_t> used;
        for (const auto& [at, n] : live) {
            for (unsigned i = 0; i < n; ++i) {
                QVERIFY(used.insert(at + i).second);
                QCOMPARE(p[at + i], (std::uint64_t(at) << 8) | i);
            }
            words += n;
        }
        QCOMPARE(p.liveWords(), words);
        QVERIFY(p.capacityWords() >= words);
        p.reset();
        QCOMPARE(p.liveWords(), std::size_t(0));
        QCOMPARE(p.capacityWords(), std::size_t(0));
    }
};

QTEST_APPLESS_MAIN(TestNodePool)
#include "TestNodePool.moc"
