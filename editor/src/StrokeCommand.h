#pragma once
// One tool stroke on the undo stack: the voxels it changed, in order. The
// first step of a stroke is pushed as a StrokeCommand; every later step of
// the same stroke merges into it (mergeWith), so a click or a whole drag is
// one undo step.
//
// Exactness: only changes that differ from the document's state when they
// are made are recorded (the caller filters), so undo (the inverse changes
// in reverse order) restores exactly the voxel set before the stroke, and
// redo exactly the one after it.

#include "Document.h"

#include <QUndoCommand>

#include <vector>

namespace voxtree::editor {

class StrokeCommand : public QUndoCommand {
public:
    static constexpr int kId = 0x5354; ///< QUndoCommand::id() of every stroke

    /// `stroke` numbers the stroke: steps merge only within one stroke.
    StrokeCommand(Document& document, std::vector<VoxelChange> changes, int stroke, const QString& text);

    void redo() override;
    void undo() override;
    int id() const override { return kId; }
    bool mergeWith(const QUndoCommand* other) override;

    int stroke() const { return mStroke; }
    const std::vector<VoxelChange>& changes() const { return mChanges; }

private:
    Document& mDocument;
    std::vector<VoxelChange> mChanges;
    int mStroke;
};

} // namespace voxtree::editor
