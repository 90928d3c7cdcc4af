#pragma once
// The one place tools are registered: the Tools menu and toolbar list them
// in this order, the first is active at start.

#include "Tool.h"

#include <memory>
#include <vector>

namespace voxtree::editor {

std::vector<std::unique_ptr<Tool>> makeTools();

} // namespace voxtree::editor
