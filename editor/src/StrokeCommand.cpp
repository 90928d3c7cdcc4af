#include "StrokeCommand.h"

namespace voxtree::editor {

StrokeCommand::StrokeCommand(Document& document, std::vector<VoxelChange> changes, int stroke, const QString& text)
    : QUndoCommand(text), mDocument(document), mChanges(std::move(changes)), mStroke(stroke)
{
}

void StrokeCommand::redo()
{
    const std::size_t applied = mDocument.apply(mChanges);
    if (applied < mChanges.size()) {
        // The edit failed part-way (the document said why): keep what was
        // done, so that undo takes back exactly that.
        mChanges.resize(applied);
        if (mChanges.empty())
            setObsolete(true);
    }
}

void StrokeCommand::undo()
{
    std::vector<VoxelChange> inverse;
    inverse.reserve(mChanges.size());
    for (auto it = mChanges.rbegin(); it != mChanges.rend(); ++it)
        inverse.push_back({it->voxel, !it->solid});
    mDocument.apply(inverse);
}

bool StrokeCommand::mergeWith(const QUndoCommand* other)
{
    const auto* next = static_cast<const StrokeCommand*>(other); // same id(): a StrokeCommand
    if (next->mStroke != mStroke || &next->mDocument != &mDocument)
        return false;
    mChanges.insert(mChanges.end(), next->mChanges.begin(), next->mChanges.end());
    return true;
}

} // namespace voxtree::editor
