#include "Document.h"

#include <voxtree/Error.h>

namespace voxtree::editor {

Document::Document(QObject* parent) : QObject(parent), mDisplayName(QStringLiteral("untitled.vxt")) {}

Document::~Document() = default;

void Document::setFilePath(const QString& path)
{
    mFilePath = path;
    mDisplayName = path.isEmpty() ? QStringLiteral("untitled.vxt") : path.section(QLatin1Char('/'), -1);
    emit filePathChanged();
}

void Document::replace(Project project, const QString& filePath, const QString& displayName)
{
    mProject = std::move(project);
    mFilePath = filePath;
    mDisplayName = displayName;
    mCursor = {};
    mSourceMesh.reset();
    emit replaced();
    emit filePathChanged();
    emit sourceMeshChanged();
}

std::string Document::sourceMeshKey(int index)
{
    return index == 0 ? std::string(kSourceMeshKey) : std::string(kSourceMeshKey) + "." + std::to_string(index + 1);
}

QStringList Document::sourceMeshPaths() const
{
    QStringList paths;
    for (int i = 0;; ++i) {
        const auto it = mProject.metadata.find(sourceMeshKey(i));
        if (it == mProject.metadata.end())
            return paths;
        paths << QString::fromStdString(it->second);
    }
}

QString Document::sourceMeshPath() const
{
    const QStringList paths = sourceMeshPaths();
    return paths.isEmpty() ? QString() : paths.back();
}

void Document::setSourceMesh(std::shared_ptr<const TriangleMesh> mesh)
{
    mSourceMesh = std::move(mesh);
    emit sourceMeshChanged();
}

void Document::swapScene(Project& project, std::shared_ptr<const TriangleMesh>& mesh)
{
    std::swap(mProject, project);
    std::swap(mSourceMesh, mesh);
    mCursor = {};
    emit replaced();
    emit sourceMeshChanged();
}

std::size_t Document::apply(std::span<const VoxelChange> changes)
{
    Octree& tree = mProject.grid.tree();
    std::vector<Index3> changed;
    changed.reserve(changes.size());
    std::size_t applied = 0;
    QString failure;
    for (const VoxelChange& c : changes) {
        try {
            if (tree.isSolid(mCursor, c.voxel.x, c.voxel.y, c.voxel.z) != c.solid) {
                tree.setSolid(mCursor, c.voxel.x, c.voxel.y, c.voxel.z, c.solid);
                changed.push_back(c.voxel);
            }
        } catch (const Error& e) {
            failure = QString::fromStdString(e.what());
            break;
        }
        ++applied;
    }
    if (!changed.empty())
        emit voxelsChanged(changed);
    if (!failure.isEmpty())
        emit editFailed(failure);
    return applied;
}

void Document::setAo(std::optional<AmbientOcclusion> ao)
{
    mProject.ao = std::move(ao);
}

void Document::applyAoUpdate(AmbientOcclusion::Update update)
{
    if (mProject.ao)
        mProject.ao->apply(std::move(update));
}

void Document::updateAo(std::span<const Box> edited)
{
    if (mProject.ao)
        mProject.ao->update(mProject.grid.tree(), edited);
}

std::optional<RayHit> Document::pick(glm::dvec3 origin, glm::dvec3 direction) const
{
    try {
        return raycast(mProject.grid, origin, direction); // the live tree: nothing to rebuild after an edit
    } catch (const Error&) {
        return std::nullopt; // a degenerate ray (zero or non-finite): nothing hit
    }
}

} // namespace voxtree::editor
