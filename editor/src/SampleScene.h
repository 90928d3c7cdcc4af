#pragma once
// Where the bundled sample scene (resources/scenes/sample.vxt) is: next to
// the executable (bin/resources/scenes, bin/../resources/scenes,
// bin/../share/voxtree/scenes) or, for a build tree, in the source tree it
// was built from.

#include <QString>

namespace voxtree::editor {

/// The first candidate that exists; empty when none does.
QString sampleScenePath();

} // namespace voxtree::editor
