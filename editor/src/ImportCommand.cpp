#include "ImportCommand.h"

namespace voxtree::editor {

ImportCommand::ImportCommand(Document& document, Project scene, std::shared_ptr<const TriangleMesh> sourceMesh,
                             const QString& text)
    : QUndoCommand(text), mDocument(document), mOther(std::move(scene)), mOtherMesh(std::move(sourceMesh))
{
}

void ImportCommand::redo()
{
    mDocument.swapScene(mOther, mOtherMesh);
}

void ImportCommand::undo()
{
    mDocument.swapScene(mOther, mOtherMesh);
}

} // namespace voxtree::editor
