#include "Tools.h"

#include "EraseTool.h"
#include "PaintTool.h"

namespace voxtree::editor {

std::vector<std::unique_ptr<Tool>> makeTools()
{
    std::vector<std::unique_ptr<Tool>> tools;
    tools.push_back(std::make_unique<PaintTool>());
    tools.push_back(std::make_unique<EraseTool>());
    return tools;
}

} // namespace voxtree::editor
