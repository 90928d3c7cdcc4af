#pragma once
// Import Mesh on the undo stack: the whole scene (voxels, frame, metadata)
// and the source mesh exchanged for another, in one step. Replace and Merge
// both end here: the worker builds the complete new scene (a fresh grid, or
// a copy of the current one with the mesh voxelized into it), and this
// command swaps it with the document's.
//
// Invariant: the command holds exactly the state the document is NOT
// showing (before redo(): the new scene; after it: the old one), so undo and
// redo are the same swap and restore the scene exactly, voxel for voxel.
// Memory: one complete extra Project per import on the stack (the octree's
// bytes() of the scene not shown), never the two of them.

#include "Document.h"

#include <QUndoCommand>

#include <memory>

namespace voxtree::editor {

class ImportCommand : public QUndoCommand {
public:
    ImportCommand(Document& document, Project scene, std::shared_ptr<const TriangleMesh> sourceMesh,
                  const QString& text);

    void redo() override;
    void undo() override;

private:
    Document& mDocument;
    Project mOther;
    std::shared_ptr<const TriangleMesh> mOtherMesh;
};

} // namespace voxtree::editor
