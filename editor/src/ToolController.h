#pragma once
// Connects the view's left-button events to the active tool: picks what is
// under the cursor (the core's ray cast through the document's octree, so
// what is hit is what is drawn), asks the tool for the step's changes,
// drops those that change nothing and pushes the rest as a StrokeCommand
// (merged per stroke) on the window's undo stack.

#include "Tool.h"

#include <QObject>
#include <QPointF>

class QUndoStack;

namespace voxtree::editor {

class VtkView;

class ToolController : public QObject {
    Q_OBJECT
public:
    ToolController(Document& document, QUndoStack& undoStack, VtkView& view, QObject* parent = nullptr);

    /// The tool left-button strokes use; not owned. Ends a stroke in progress.
    void setTool(Tool* tool);
    Tool* tool() const { return mTool; }
    bool strokeActive() const { return mStrokeActive; }
    /// While disabled (a file job runs), presses start no stroke; disabling
    /// ends a stroke in progress.
    void setEnabled(bool enabled);
    bool isEnabled() const { return mEnabled; }

    /// The brush every tool uses (radius clamped to 0..Brush::kMaxRadius).
    const Brush& brush() const { return mBrush; }
    void setBrush(Brush brush);

    /// What is under widget point `pos` of the view.
    std::optional<Pick> pickAt(QPointF pos) const;

signals:
    void brushChanged(const voxtree::editor::Brush& brush);

private:
    void press(QPointF pos);
    void drag(QPointF pos);
    void release();
    void stepAt(QPointF pos);

    Document& mDocument;
    QUndoStack& mUndoStack;
    VtkView& mView;
    Tool* mTool = nullptr;
    Brush mBrush;
    bool mStrokeActive = false;
    bool mEnabled = true;
    int mStroke = 0;
};

} // namespace voxtree::editor
