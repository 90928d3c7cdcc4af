// The rendering test: the sample scene from the reset camera in a view of
// fixed size, compared with a PNG baseline within a tolerance. A missing or
// mismatching baseline writes the actual frame next to the build
// (tests/editor/<name>.actual.png in the build tree) and fails; to accept a
// new look, copy that file over tests/editor/baselines/<name>.png.
#include "EditorTestSupport.h"

#include <QDir>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

constexpr QSize kViewSize(480, 360);
/// A pixel differs when a channel is off by more than this...
constexpr int kChannelTolerance = 24;
/// ...and the frame matches when at most this fraction of pixels differ
/// (room for another Mesa's rasterisation of edges, not for a missing wall).
constexpr double kMaxDifferingFraction = 0.01;

} // namespace

class TestRenderBaseline : public QObject {
    Q_OBJECT
public:
    static void initMain() { test::initGuiTestMain(); }

private slots:
    void sampleFromTheResetCamera();

private:
    static void compareWithBaseline(const QImage& frame, const QString& name);
};

void TestRenderBaseline::compareWithBaseline(const QImage& frame, const QString& name)
{
    const QString baselinePath = QStringLiteral(VOXTREE_BASELINE_DIR "/") + name + QStringLiteral(".png");
    const QString actualPath = QStringLiteral(VOXTREE_FRAME_OUTPUT_DIR "/") + name + QStringLiteral(".actual.png");
    const QImage baseline(baselinePath);
    if (baseline.isNull()) {
        QVERIFY(frame.save(actualPath));
        QFAIL(qPrintable(QStringLiteral("no baseline %1; wrote the actual frame to %2").arg(baselinePath, actualPath)));
    }
    const double differing = test::differingFraction(frame, baseline, kChannelTolerance);
    if (frame.size() != baseline.size() || differing > kMaxDifferingFraction) {
        QVERIFY(frame.save(actualPath));
        QFAIL(qPrintable(QStringLiteral("%1 of the pixels differ from %2 (size %3x%4 vs %5x%6); wrote %7")
                             .arg(differing)
                             .arg(baselinePath)
                             .arg(frame.width())
                             .arg(frame.height())
                             .arg(baseline.width())
                             .arg(baseline.height())
                             .arg(actualPath)));
    }
    QFile::remove(actualPath);
}

void TestRenderBaseline::sampleFromTheResetCamera()
{
    MainWindow window;
    QVERIFY(test::startSampleAt(window, kViewSize));
    window.resetCamera(); // View > Reset Camera: depends on the view's aspect
    const QImage frame = window.view().grabFramebuffer().convertToFormat(QImage::Format_RGB32);
    QCOMPARE(frame.size(), kViewSize * window.view().devicePixelRatio());
    compareWithBaseline(frame, QStringLiteral("sample-reset-camera"));
}

QTEST_MAIN(TestRenderBaseline)
#include "TestRenderBaseline.moc"
