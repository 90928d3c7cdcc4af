#include "OctreePanel.h"

#include <QHeaderView>
#include <QLocale>
#include <QTableWidget>

namespace voxtree::editor {

std::vector<LevelStats> levelStats(const Octree& tree, double voxelSize)
{
    const std::vector<std::uint64_t> nodes = tree.nodesPerLevel();
    std::vector<std::uint64_t> full(nodes.size(), 0);
    tree.forEachLeaf([&](const Octree::Node& n) { ++full[std::size_t(n.level)]; });
    std::vector<LevelStats> rows;
    for (int level = tree.levels(); level >= 0; --level) {
        LevelStats s;
        s.level = level;
        s.nodes = nodes[std::size_t(level)];
        s.fullNodes = full[std::size_t(level)];
        s.nodeVoxels = nodeSize(level);
        s.nodeMetres = double(s.nodeVoxels) * voxelSize;
        if (level == tree.levels())
            s.bytes = 8; // the root word, always there
        else if (level >= 2)
            s.bytes = 8 * (s.nodes - s.fullNodes);
        rows.push_back(s);
    }
    return rows;
}

namespace {

QString metres(double m)
{
    if (m >= 1.0)
        return QStringLiteral("%1 m").arg(m, 0, 'g', 4);
    if (m >= 1e-3)
        return QStringLiteral("%1 mm").arg(m * 1e3, 0, 'g', 4);
    return QStringLiteral("%1 µm").arg(m * 1e6, 0, 'g', 4);
}

QTableWidgetItem* cell(const QString& text, bool number = true)
{
    auto* item = new QTableWidgetItem(text);
    item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsSelectable);
    item->setTextAlignment(number ? (Qt::AlignRight | Qt::AlignVCenter) : (Qt::AlignLeft | Qt::AlignVCenter));
    return item;
}

} // namespace

OctreePanel::OctreePanel(QWidget* parent) : QDockWidget(tr("Octree"), parent), mTable(new QTableWidget(this))
{
    setObjectName(QStringLiteral("octreePanel"));
    mTable->setObjectName(QStringLiteral("octreeTable"));
    mTable->setColumnCount(ColumnCount);
    mTable->setHorizontalHeaderLabels({tr("Level"), tr("Nodes"), tr("Node (voxels)"), tr("Node size"), tr("Bytes")});
    mTable->verticalHeader()->hide();
    mTable->verticalHeader()->setDefaultSectionSize(mTable->fontMetrics().height() + 6);
    mTable->setSizeAdjustPolicy(QAbstractScrollArea::AdjustToContents); // the dock is as wide as the table
    mTable->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    mTable->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    mTable->setEditTriggers(QAbstractItemView::NoEditTriggers);
    mTable->setSelectionBehavior(QAbstractItemView::SelectRows);
    setWidget(mTable);
    connect(mTable, &QTableWidget::itemChanged, this, &OctreePanel::itemChanged);
}

int OctreePanel::rowOfLevel(int level) const
{
    return level < 0 || level > mLevels ? -1 : mLevels - level;
}

void OctreePanel::setOverlayShown(int level, bool shown)
{
    if (shown)
        mShown.insert(level);
    else
        mShown.erase(level);
    const int row = rowOfLevel(level);
    if (QTableWidgetItem* item = row >= 0 ? mTable->item(row, LevelColumn) : nullptr) {
        mUpdating = true;
        item->setCheckState(shown ? Qt::Checked : Qt::Unchecked);
        mUpdating = false;
    }
}

void OctreePanel::itemChanged(QTableWidgetItem* item)
{
    if (mUpdating || item->column() != LevelColumn || !(item->flags() & Qt::ItemIsUserCheckable))
        return;
    const int level = mLevels - item->row();
    const bool shown = item->checkState() == Qt::Checked;
    if (shown == isOverlayShown(level))
        return;
    if (shown)
        mShown.insert(level);
    else
        mShown.erase(level);
    emit overlayToggled(level, shown);
}

void OctreePanel::refresh(const Octree& tree, double voxelSize)
{
    const std::vector<LevelStats> rows = levelStats(tree, voxelSize);
    const QLocale locale;
    mUpdating = true;
    mLevels = tree.levels();
    mTable->setRowCount(int(rows.size()) + 1);
    std::uint64_t nodes = 0;
    for (int r = 0; r < int(rows.size()); ++r) {
        const LevelStats& s = rows[std::size_t(r)];
        nodes += s.nodes;
        QTableWidgetItem* level = cell(QString::number(s.level));
        level->setFlags(level->flags() | Qt::ItemIsUserCheckable);
        level->setCheckState(isOverlayShown(s.level) ? Qt::Checked : Qt::Unchecked);
        level->setToolTip(tr("Show the boxes of level %1's nodes in the view").arg(s.level));
        mTable->setItem(r, LevelColumn, level);
        mTable->setItem(r, NodesColumn, cell(locale.toString(qulonglong(s.nodes))));
        mTable->setItem(r, SizeVoxelsColumn, cell(QString::number(s.nodeVoxels) + QStringLiteral("³")));
        mTable->setItem(r, SizeMetresColumn, cell(metres(s.nodeMetres)));
        mTable->setItem(r, BytesColumn, cell(locale.toString(qulonglong(s.bytes))));
    }
    const int total = int(rows.size());
    mTable->setItem(total, LevelColumn, cell(tr("total"), false));
    mTable->setItem(total, NodesColumn, cell(locale.toString(qulonglong(nodes))));
    mTable->setItem(total, SizeVoxelsColumn, cell(QString()));
    mTable->setItem(total, SizeMetresColumn, cell(QString()));
    mTable->setItem(total, BytesColumn, cell(locale.toString(qulonglong(tree.bytes()))));
    mUpdating = false;
}

} // namespace voxtree::editor
