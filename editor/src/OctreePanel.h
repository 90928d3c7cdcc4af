#pragma once
// The Octree panel: one row per level, root first, with the logical node
// count (Octree::nodesPerLevel), the node size in voxels and metres, and
// the bytes that level's nodes take in storage; a last row with the totals
// (Octree::bytes()).
//
// Bytes per level, from the storage layout documented in voxtree/Octree.h:
// every partial node at levels 2 and up is one 8-byte word (a record at
// levels >= 3, a brick at level 2), full and empty nodes are bits in their
// parent, levels 0 and 1 live inside the bricks, and the root is always one
// word. Partial = logical nodes minus full ones (forEachLeaf).
//
// Each level's Level cell is checkable: it shows or hides that level's
// boxes in the level overlay (LevelOverlay). The panel only reports the
// user's clicks (overlayToggled) and shows what it is told
// (setOverlayShown); MainWindow decides, and keeps View > Level Overlay in
// step. Check states survive refresh().

#include <voxtree/Octree.h>

#include <QDockWidget>

#include <cstdint>
#include <set>
#include <vector>

class QTableWidget;
class QTableWidgetItem;

namespace voxtree::editor {

/// One row of the panel (exposed for tests and the status bar).
struct LevelStats {
    int level = 0;
    std::uint64_t nodes = 0;
    std::uint64_t fullNodes = 0;
    std::int64_t nodeVoxels = 1; ///< voxels per axis of one node
    double nodeMetres = 0.0;
    std::uint64_t bytes = 0;
};

/// Statistics of every level, root (level tree.levels()) first.
std::vector<LevelStats> levelStats(const Octree& tree, double voxelSize);

class OctreePanel : public QDockWidget {
    Q_OBJECT
public:
    enum Column { LevelColumn, NodesColumn, SizeVoxelsColumn, SizeMetresColumn, BytesColumn, ColumnCount };

    explicit OctreePanel(QWidget* parent = nullptr);

    /// Recomputes the table from the tree (O(nodes)).
    void refresh(const Octree& tree, double voxelSize);
    QTableWidget* table() const { return mTable; }
    /// Row of `level` in the table (root first), -1 when there is none.
    int rowOfLevel(int level) const;

    /// Checks or unchecks `level`'s Level cell without emitting overlayToggled.
    void setOverlayShown(int level, bool shown);
    bool isOverlayShown(int level) const { return mShown.count(level) != 0; }

signals:
    /// The user checked or unchecked `level`'s Level cell.
    void overlayToggled(int level, bool shown);

private:
    void itemChanged(QTableWidgetItem* item);

    QTableWidget* mTable;
    std::set<int> mShown;
    int mLevels = -1; ///< levels of the tree last shown
    bool mUpdating = false;
};

} // namespace voxtree::editor
