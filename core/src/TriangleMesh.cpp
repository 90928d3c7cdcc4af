#include <voxtree/Error.h>
#include <voxtree/TriangleMesh.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

namespace voxtree {

namespace {

bool finite(const glm::dvec3& p)
{
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

std::string describe(const glm::dvec3& p)
{
    std::ostringstream s;
    s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
    return s.str();
}

} // namespace

void TriangleMesh::Bounds::include(const glm::dvec3& p)
{
    if (empty()) {
        min = max = p;
        return;
    }
    min = glm::min(min, p);
    max = glm::max(max, p);
}

TriangleMesh::TriangleMesh(std::vector<glm::dvec3> vertices, std::vector<Triangle> triangles)
    : mVertices(std::move(vertices)), mTriangles(std::move(triangles))
{
    if (mVertices.size() > kMaxElements || mTriangles.size() > kMaxElements)
        throw Error(Error::Kind::InvalidArgument,
                    "a mesh holds at most " + std::to_string(kMaxElements) + " vertices and triangles");
    for (std::size_t i = 0; i < mVertices.size(); ++i)
        if (!finite(mVertices[i]))
            throw Error(Error::Kind::InvalidArgument,
                        "vertex " + std::to_string(i) + " is not finite: " + describe(mVertices[i]));
    for (std::size_t t = 0; t < mTriangles.size(); ++t)
        for (std::uint32_t v : mTriangles[t])
            if (v >= mVertices.size())
                throw Error(Error::Kind::InvalidArgument, "triangle " + std::to_string(t) + " uses vertex " +
                                                              std::to_string(v) + " of " +
                                                              std::to_string(mVertices.size()));
}

std::uint32_t TriangleMesh::addVertex(const glm::dvec3& p)
{
    if (!finite(p))
        throw Error(Error::Kind::InvalidArgument,
                    "vertex " + std::to_string(mVertices.size()) + " is not finite: " + describe(p));
    if (mVertices.size() >= kMaxElements)
        throw Error(Error::Kind::InvalidArgument, "a mesh holds at most " + std::to_string(kMaxElements) + " vertices");
    mVertices.push_back(p);
    mTopology.clear();
    return std::uint32_t(mVertices.size() - 1);
}

void TriangleMesh::addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c)
{
    const std::size_t n = mVertices.size();
    if (a >= n || b >= n || c >= n)
        throw Error(Error::Kind::InvalidArgument, "triangle (" + std::to_string(a) + ", " + std::to_string(b) + ", " +
                                                      std::to_string(c) + ") uses a vertex beyond the " +
                                                      std::to_string(n) + " there are");
    if (mTriangles.size() >= kMaxElements)
        throw Error(Error::Kind::InvalidArgument,
                    "a mesh holds at most " + std::to_string(kMaxElements) + " triangles");
    mTriangles.push_back({a, b, c});
    mTopology.clear();
}

TriangleMesh::Bounds TriangleMesh::bounds() const
{
    // Bounds::include without its empty() test per vertex: the same
    // glm::min / glm::max sequence from the first vertex on.
    Bounds b;
    if (mTriangles.empty())
        return b;
    glm::dvec3 lo = mVertices[mTriangles[0][0]], hi = lo;
    for (const Triangle& t : mTriangles)
        for (std::uint32_t v : t) {
            lo = glm::min(lo, mVertices[v]);
            hi = glm::max(hi, mVertices[v]);
        }
    b.min = lo;
    b.max = hi;
    return b;
}

void TriangleMesh::transform(const glm::dmat4& m)
{
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r]))
                throw Error(Error::Kind::InvalidArgument, "the mesh transform has a non-finite entry");
    // glm is column-major: m[c][r]. The bottom row must be (0, 0, 0, 1).
    if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
        throw Error(Error::Kind::InvalidArgument, "the mesh transform is not affine (bottom row must be 0 0 0 1)");
    std::vector<glm::dvec3> moved(mVertices.size());
    for (std::size_t i = 0; i < mVertices.size(); ++i) {
        const glm::dvec3& p = mVertices[i];
        moved[i] = glm::dvec3(m[0]) * p.x + glm::dvec3(m[1]) * p.y + glm::dvec3(m[2]) * p.z + glm::dvec3(m[3]);
        if (!finite(moved[i]))
            throw Error(Error::Kind::InvalidArgument,
                        "the mesh transform maps vertex " + std::to_string(i) + " to a non-finite position");
    }
    mVertices = std::move(moved);
    mTopology.clear(); // exact welding may differ after rounding
    if (glm::determinant(glm::dmat3(m)) < 0.0)
        for (Triangle& t : mTriangles)
            std::swap(t[1], t[2]);
}

void TriangleMesh::append(const TriangleMesh& other, const glm::dmat4& m)
{
    TriangleMesh moved = other;
    moved.transform(m);
    if (mVertices.size() + moved.mVertices.size() > kMaxElements ||
        mTriangles.size() + moved.mTriangles.size() > kMaxElements)
        throw Error(Error::Kind::InvalidArgument,
                    "a mesh holds at most " + std::to_string(kMaxElements) + " vertices and triangles");
    const auto base = std::uint32_t(mVertices.size());
    mVertices.insert(mVertices.end(), moved.mVertices.begin(), moved.mVertices.end());
    mTriangles.reserve(mTriangles.size() + moved.mTriangles.size());
    for (const Triangle& t : moved.mTriangles)
        mTriangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    mTopology.clear();
}

bool TriangleMesh::isDegenerate(std::size_t triangle) const
{
    const Triangle& t = mTriangles[triangle];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        return true;
    const glm::dvec3& a = mVertices[t[0]];
    const glm::dvec3 n = glm::cross(mVertices[t[1]] - a, mVertices[t[2]] - a);
    return n.x == 0.0 && n.y == 0.0 && n.z == 0.0;
}

std::size_t TriangleMesh::removeDegenerate()
{
    std::size_t kept = 0;
    for (std::size_t t = 0; t < mTriangles.size(); ++t)
        if (!isDegenerate(t))
            mTriangles[kept++] = mTriangles[t];
    const std::size_t removed = mTriangles.size() - kept;
    mTriangles.resize(kept);
    if (removed)
        mTopology.clear();
    return removed;
}

double TriangleMesh::signedVolume() const
{
    // Relative to the first vertex, so a mesh far from the origin keeps its digits.
    if (mTriangles.empty())
        return 0.0;
    const glm::dvec3 o = mVertices[mTriangles[0][0]];
    double v = 0.0;
    for (const Triangle& t : mTriangles)
        v += glm::dot(mVertices[t[0]] - o, glm::cross(mVertices[t[1]] - o, mVertices[t[2]] - o));
    return v / 6.0;
}

double TriangleMesh::area() const
{
    double a = 0.0;
    for (const Triangle& t : mTriangles)
        a += glm::length(glm::cross(mVertices[t[1]] - mVertices[t[0]], mVertices[t[2]] - mVertices[t[0]]));
    return a / 2.0;
}

TriangleMesh::TopologyCache& TriangleMesh::TopologyCache::operator=(const TopologyCache& o)
{
    if (this != &o) {
        const std::optional<Topology> v = o.get();
        std::lock_guard lock(mMutex);
        mValue = v;
    }
    return *this;
}

TriangleMesh::TopologyCache& TriangleMesh::TopologyCache::operator=(TopologyCache&& o) noexcept
{
    if (this != &o) {
        const std::optional<Topology> v = o.take();
        std::lock_guard lock(mMutex);
        mValue = v;
    }
    return *this;
}

std::optional<TriangleMesh::Topology> TriangleMesh::TopologyCache::get() const
{
    std::lock_guard lock(mMutex);
    return mValue;
}

void TriangleMesh::TopologyCache::set(const Topology& t) const
{
    std::lock_guard lock(mMutex);
    mValue = t;
}

void TriangleMesh::TopologyCache::clear()
{
    std::lock_guard lock(mMutex);
    mValue.reset();
}

std::optional<TriangleMesh::Topology> TriangleMesh::TopologyCache::take() noexcept
{
    std::lock_guard lock(mMutex);
    std::optional<Topology> v = mValue;
    mValue.reset();
    return v;
}

TriangleMesh::Topology TriangleMesh::topology() const
{
    if (const std::optional<Topology> known = mTopology.get())
        return *known;
    const Topology t = computeTopology();
    mTopology.set(t);
    return t;
}

TriangleMesh::Topology TriangleMesh::computeTopology() const
{
    // Weld exactly equal positions: STL has no shared vertices at all, and
    // OBJ files often split vertices by texture coordinate.
    std::vector<std::uint32_t> order(mVertices.size());
    std::iota(order.begin(), order.end(), 0u);
    const auto less = [&](std::uint32_t a, std::uint32_t b) {
        const glm::dvec3 &p = mVertices[a], &q = mVertices[b];
        if (p.x != q.x)
            return p.x < q.x;
        if (p.y != q.y)
            return p.y < q.y;
        return p.z < q.z;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<std::uint32_t> weld(mVertices.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        weld[order[i]] = (i > 0 && !less(order[i - 1], order[i])) ? weld[order[i - 1]] : order[i];

    // One entry per triangle edge: (low vertex, high vertex) and whether the
    // triangle runs low -> high.
    struct HalfEdge {
        std::uint64_t key;
        bool forward;
    };
    std::vector<HalfEdge> edges;
    edges.reserve(mTriangles.size() * 3);
    for (const Triangle& t : mTriangles) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = weld[t[std::size_t(k)]], b = weld[t[std::size_t((k + 1) % 3)]];
            if (a == b)
                continue;
            const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
            edges.push_back({(std::uint64_t(lo) << 32) | hi, a == lo});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const HalfEdge& a, const HalfEdge& b) { return a.key < b.key; });
    Topology topo;
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        unsigned forward = 0;
        while (j < edges.size() && edges[j].key == edges[i].key)
            forward += edges[j++].forward ? 1u : 0u;
        const std::size_t uses = j - i;
        ++topo.edges;
        if (uses == 1)
            ++topo.boundaryEdges;
        else if (uses > 2)
            ++topo.nonManifoldEdges;
        else if (forward != 1)
            ++topo.inconsistentEdges;
        i = j;
    }
    return topo;
}

} // namespace voxtree
