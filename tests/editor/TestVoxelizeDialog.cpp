// The voxelize dialog's estimate: at once for small meshes; off the GUI
// thread for big ones, with OK disabled until the answer for the current
// settings has arrived, stale answers dropped, and a dialog closed mid-way
// left safely. (The dialog's settings themselves are driven through the
// real Import flow in TestImportMesh.)
#include <VoxelizeDialog.h>

#include <QApplication>
#include <QDialogButtonBox>
#include <QLabel>
#include <QLocale>
#include <QPushButton>
#include <QSpinBox>
#include <QTest>
#include <QThreadPool>

#include <cmath>
#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

/// A closed torus of 2 n^2 triangles.
std::shared_ptr<const TriangleMesh> torus(int n)
{
    std::vector<glm::dvec3> v;
    std::vector<TriangleMesh::Triangle> t;
    const double step = 2.0 * 3.14159265358979323846 / n;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            v.push_back({(2.0 + std::cos(j * step)) * std::cos(i * step),
                         (2.0 + std::cos(j * step)) * std::sin(i * step), std::sin(j * step)});
    const auto id = [n](int i, int j) { return std::uint32_t(((i + n) % n) * n + (j + n) % n); };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return std::make_shared<const TriangleMesh>(std::move(v), std::move(t));
}

/// A torus just big enough for the worker-thread path.
std::shared_ptr<const TriangleMesh> bigTorus()
{
    const int n = int(std::ceil(std::sqrt(double(VoxelizeDialog::kAsyncEstimateTriangles) / 2.0)));
    return torus(n);
}

QPushButton* ok(VoxelizeDialog& d)
{
    return d.findChild<QDialogButtonBox*>(QStringLiteral("buttonBox"))->button(QDialogButtonBox::Ok);
}

QString estimateText(VoxelizeDialog& d)
{
    return d.findChild<QLabel*>(QStringLiteral("estimateLabel"))->text();
}

/// The voxel count as the label shows it, for the dialog's current settings.
QString expectedVoxels(const TriangleMesh& mesh, const VoxelizeDialog& d)
{
    return QLocale().toString(qulonglong(Voxelizer::estimate(mesh, d.options()).voxels));
}

} // namespace

class TestVoxelizeDialog : public QObject {
    Q_OBJECT

private slots:
    void smallMeshIsEstimatedAtOnce()
    {
        const auto mesh = torus(40);
        QVERIFY(mesh->triangles().size() < VoxelizeDialog::kAsyncEstimateTriangles);
        VoxelizeDialog d(mesh, QStringLiteral("torus"), VoxelGrid(4, GridFrame()));
        QVERIFY(!d.estimating());
        QVERIFY(d.acceptable());
        QVERIFY(ok(d)->isEnabled());
        QVERIFY(estimateText(d).contains(expectedVoxels(*mesh, d)));
    }

    void bigMeshIsEstimatedOffTheGuiThread()
    {
        const auto mesh = bigTorus();
        VoxelizeDialog d(mesh, QStringLiteral("torus"), VoxelGrid(4, GridFrame()));
        // Straight after construction the answer cannot be there yet: the
        // worker's result only comes back through the event loop.
        QVERIFY(d.estimating());
        QVERIFY(!d.acceptable());
        QVERIFY(!ok(d)->isEnabled());
        QVERIFY(estimateText(d).contains(QStringLiteral("estimating")));
        QTRY_VERIFY_WITH_TIMEOUT(!d.estimating(), 30000);
        QVERIFY(d.acceptable());
        QVERIFY(ok(d)->isEnabled());
        QVERIFY2(estimateText(d).contains(expectedVoxels(*mesh, d)), qPrintable(estimateText(d)));
    }

    void onlyTheLatestSettingsCount()
    {
        const auto mesh = bigTorus();
        VoxelizeDialog d(mesh, QStringLiteral("torus"), VoxelGrid(4, GridFrame()));
        auto* resolution = d.findChild<QSpinBox*>(QStringLiteral("resolutionSpin"));
        for (const int r : {16, 300, 64, 200, 96})
            resolution->setValue(r);
        QVERIFY(d.estimating());
        QTRY_VERIFY_WITH_TIMEOUT(!d.estimating(), 30000);
        QCOMPARE(d.options().resolution, 96);
        QVERIFY2(estimateText(d).contains(expectedVoxels(*mesh, d)), qPrintable(estimateText(d)));
        // And a refusal arrives the same way: OK stays off, with the reason.
        d.setBudget(1024);
        QVERIFY(!ok(d)->isEnabled());
        QTRY_VERIFY_WITH_TIMEOUT(!d.estimating(), 30000);
        QVERIFY(!d.acceptable());
        QVERIFY(!ok(d)->isEnabled());
        QVERIFY(d.findChild<QLabel*>(QStringLiteral("estimateWarning"))->text().contains(QStringLiteral("budget")));
    }

    void closingWhileEstimatingIsSafe()
    {
        const auto mesh = bigTorus();
        auto* d = new VoxelizeDialog(mesh, QStringLiteral("torus"), VoxelGrid(4, GridFrame()));
        d->findChild<QSpinBox*>(QStringLiteral("resolutionSpin"))->setValue(77);
        QVERIFY(d->estimating());
        delete d; // the worker still holds the mesh; its answer must find no dialog
        QVERIFY(QThreadPool::globalInstance()->waitForDone(30000));
        QCoreApplication::sendPostedEvents();
        QCoreApplication::processEvents();
        QCOMPARE(mesh.use_count(), 1L); // the worker let go of it
    }
};

QTEST_MAIN(TestVoxelizeDialog)
#include "TestVoxelizeDialog.moc"
