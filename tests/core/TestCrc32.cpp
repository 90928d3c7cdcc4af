// Tests for voxtree/Crc32.h against published check values.
#include <voxtree/Crc32.h>

#include <QTest>

#include <string>
#include <vector>

using namespace voxtree;

namespace {
std::span<const std::uint8_t> bytesOf(const std::string& s)
{
    return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}
} // namespace

class TestCrc32 : public QObject {
    Q_OBJECT

private slots:
    void knownValues()
    {
        QCOMPARE(Crc32::of(bytesOf("")), 0x00000000u);
        QCOMPARE(Crc32::of(bytesOf("123456789")), 0xCBF43926u); // the standard check value
        QCOMPARE(Crc32::of(bytesOf("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
    }

    void incrementalEqualsOneShot()
    {
        std::vector<std::uint8_t> data(1000);
        for (std::size_t i = 0; i < data.size(); ++i)
            data[i] = std::uint8_t(i * 131 + 7);
        const std::uint32_t whole = Crc32::of(data);
        for (std::size_t cut : {0, 1, 7, 8, 9, 500, 999, 1000}) {
            Crc32 c;
            c.update(std::span(data).first(cut));
            c.update(std::span(data).subspan(cut));
            QCOMPARE(c.value(), whole);
        }
        data[500] ^= 1;
        QVERIFY(Crc32::of(data) != whole);
    }
};

QTEST_APPLESS_MAIN(TestCrc32)
#include "TestCrc32.moc"
