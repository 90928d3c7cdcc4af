#include "MeshFileCheck.h"

#include <voxtree/Error.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string_view>

namespace voxtree {

namespace {

using Format = MeshFileCheck::Format;

constexpr std::size_t kHeadBytes = 1 << 20; ///< enough for any sane PLY/OFF header
constexpr std::uint64_t kMaxCount = 0xFFFFFFFFull;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why)
{
    throw Error(Error::Kind::Format, MeshFileCheck::quoted(path) + why);
}

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string readHead(const std::filesystem::path& path, std::uint64_t size)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(Error::Kind::Io, MeshFileCheck::quoted(path) + "cannot be opened");
    std::string head(std::size_t(std::min<std::uint64_t>(size, kHeadBytes)), '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    return head;
}

/// Refuses UTF-16/32 text and binary data where text is expected.
void checkText(const std::filesystem::path& path, std::string_view head, const char* what)
{
    const auto b = [&](std::size_t i) { return i < head.size() ? static_cast<unsigned char>(head[i]) : 0x100u; };
    if ((b(0) == 0xFF && b(1) == 0xFE) || (b(0) == 0xFE && b(1) == 0xFF))
        fail(path, "is UTF-16 text (byte-order mark); save it as ASCII or UTF-8 " + std::string(what));
    if (b(0) == 0x00 && b(1) == 0x00 && b(2) == 0xFE && b(3) == 0xFF)
        fail(path, "is UTF-32 text (byte-order mark); save it as ASCII or UTF-8 " + std::string(what));
    const std::string_view start = head.substr(0, 4096);
    if (start.find('\0') != std::string_view::npos)
        fail(path, "contains NUL bytes (binary data, or UTF-16 text without a byte-order mark), not " +
                       std::string(what) + " text");
}

std::string_view trim(std::string_view s)
{
    const auto first = s.find_first_not_of(" \t\r\n\f\v");
    if (first == std::string_view::npos)
        return {};
    const auto last = s.find_last_not_of(" \t\r\n\f\v");
    return s.substr(first, last - first + 1);
}

/// Splits off the next whitespace-separated token.
std::string_view nextToken(std::string_view& s)
{
    const auto first = s.find_first_not_of(" \t\r\n\f\v");
    if (first == std::string_view::npos) {
        s = {};
        return {};
    }
    s.remove_prefix(first);
    const auto end = std::min(s.find_first_of(" \t\r\n\f\v"), s.size());
    const std::string_view t = s.substr(0, end);
    s.remove_prefix(end);
    return t;
}

enum class Num { Ok, NotNumber, NonFinite };

Num parseDouble(std::string_view t, double& v)
{
    if (!t.empty() && t[0] == '+')
        t.remove_prefix(1);
    if (t.empty())
        return Num::NotNumber;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == t.data() + t.size()) {
        // from_chars reports underflow the same way; only overflow is infinite.
        const std::string s(t);
        v = std::strtod(s.c_str(), nullptr);
        return std::isfinite(v) ? Num::Ok : Num::NonFinite;
    }
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
        return Num::NotNumber;
    return std::isfinite(v) ? Num::Ok : Num::NonFinite;
}

bool parseCount(std::string_view t, std::uint64_t& v)
{
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

/// Reads three coordinates from `rest`; Ok, NotNumber (the reader would
/// skip or misread the line) or NonFinite.
Num parse3(std::string_view rest, glm::dvec3& p)
{
    Num worst = Num::Ok;
    for (int i = 0; i < 3; ++i) {
        double v = 0;
        const Num n = parseDouble(nextToken(rest), v);
        if (n == Num::NotNumber)
            return n;
        if (n == Num::NonFinite)
            worst = n;
        p[i] = v;
    }
    return worst;
}

std::string excerpt(std::string_view line)
{
    std::string s(line.substr(0, 60));
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20)
            c = ' ';
    return line.size() > 60 ? s + "..." : s;
}

/// a * b + c, saturating at 2^64 - 1 (header counts can be anything).
std::uint64_t mulAdd(std::uint64_t a, std::uint64_t b, std::uint64_t c)
{
    unsigned __int128 r = (unsigned __int128)a * b + c;
    return r > std::numeric_limits<std::uint64_t>::max() ? std::numeric_limits<std::uint64_t>::max() : std::uint64_t(r);
}

void checkFits(const std::filesystem::path& path, const std::string& promise, std::uint64_t need, std::uint64_t have)
{
    if (need > have)
        fail(path, "header promises " + promise + ", which needs at least " + std::to_string(need) +
                       " bytes, but the file has only " + std::to_string(have) + " (truncated or corrupt)");
}

// ------------------------------------------------------------------- OBJ

/// True for an OBJ face vertex reference: v, v/t, v//n or v/t/n, each an
/// optionally signed integer, the vertex index present (OpenMesh's reader
/// aborts the process on a face line none of whose references has one,
/// and silently drops the references that lack it).
bool isFaceVertex(std::string_view t)
{
    int part = 0;
    std::size_t i = 0;
    while (true) {
        if (i < t.size() && (t[i] == '-' || t[i] == '+'))
            ++i;
        const std::size_t digits = i;
        while (i < t.size() && t[i] >= '0' && t[i] <= '9')
            ++i;
        if (part == 0 && i == digits)
            return false; // no vertex index
        if (part > 0 && i == digits && i > 0 && (t[i - 1] == '-' || t[i - 1] == '+'))
            return false; // a sign without digits
        if (i == t.size())
            return true;
        if (t[i] != '/' || ++part > 2)
            return false;
        ++i;
    }
}

void checkObj(const std::filesystem::path& path, MeshFileCheck::Facts& f)
{
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::uint64_t lineNo = 0, faces = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.find('\0') != std::string::npos)
            fail(path, "line " + std::to_string(lineNo) + " contains NUL bytes: binary data, not OBJ text");
        std::string_view rest = trim(line);
        if (lineNo == 1 && rest.substr(0, 3) == "\xEF\xBB\xBF") {
            // OpenMesh does not skip a UTF-8 byte-order mark: harmless before a
            // comment, but it would silently drop a first vertex or face.
            rest = trim(rest.substr(3));
            if (!rest.empty() && rest[0] != '#')
                fail(path, "starts with a UTF-8 byte-order mark directly before data; remove the mark");
        }
        if (rest.empty() || rest[0] == '#')
            continue;
        const std::string_view key = nextToken(rest);
        if (key == "v") {
            glm::dvec3 p;
            const Num n = parse3(rest, p);
            if (n == Num::NonFinite)
                fail(path, "vertex " + std::to_string(f.doubles.size() + 1) + " (line " + std::to_string(lineNo) +
                               ") is not finite: '" + excerpt(line) + "'");
            if (n == Num::Ok)
                f.doubles.push_back(p);
        } else if (key == "f") {
            ++faces;
            for (std::string_view refs = rest.substr(0, rest.find('#'));;) {
                const std::string_view t = nextToken(refs);
                if (t.empty())
                    break;
                if (!isFaceVertex(t))
                    fail(path, "face " + std::to_string(faces) + " (line " + std::to_string(lineNo) +
                                   ") has a vertex reference without a vertex index: '" + excerpt(std::string(t)) +
                                   "' (expected v, v/t, v//n or v/t/n)");
            }
        }
    }
    f.declaredFaces = std::int64_t(faces);
    f.maxVertices = f.doubles.size();
    f.maxFaceIndices = f.fileBytes / 2 + 3;
    f.haveDoubles = true;
}

// ------------------------------------------------------------------- STL

void checkStl(const std::filesystem::path& path, const std::string& head, MeshFileCheck::Facts& f)
{
    const std::uint64_t size = f.fileBytes;
    std::uint32_t n = 0;
    if (size >= 84)
        std::memcpy(&n, head.data() + 80, 4); // little-endian host (x86-64, aarch64)
    if (size >= 84 && 84 + 50 * std::uint64_t(n) == size) {
        f.binary = true;
        f.formatName = "stl-binary";
        f.declaredFaces = n;
        f.maxVertices = 3 * std::uint64_t(n);
        f.maxFaceIndices = 3 * std::uint64_t(n);
        std::ifstream in(path, std::ios::binary);
        in.seekg(84);
        std::array<char, 50> rec;
        for (std::uint32_t t = 0; t < n; ++t) {
            in.read(rec.data(), 50);
            float c[9];
            std::memcpy(c, rec.data() + 12, sizeof c);
            for (int i = 0; i < 9; ++i)
                if (!std::isfinite(c[i]))
                    fail(path, "triangle " + std::to_string(t + 1) + " has a non-finite vertex coordinate (vertex " +
                                   std::to_string(3 * std::uint64_t(t) + std::uint64_t(i / 3) + 1) + ")");
        }
        return;
    }
    const std::string_view start = trim(std::string_view(head).substr(0, 512));
    const bool solid = lower(std::string(start.substr(0, 5))) == "solid";
    const bool nul = std::string_view(head).substr(0, 4096).find('\0') != std::string_view::npos;
    if (!solid || nul) {
        if (size < 84)
            fail(path, "is " + std::to_string(size) +
                           " bytes, shorter than a binary STL header (84), and is not ASCII STL (no 'solid')");
        checkFits(path, std::to_string(n) + " triangles (binary STL)", mulAdd(50, n, 84), size);
        fail(path, "binary STL header promises " + std::to_string(n) + " triangles (" +
                       std::to_string(mulAdd(50, n, 84)) + " bytes) but the file has " + std::to_string(size) +
                       " bytes (trailing data or corrupt)");
    }
    checkText(path, head, "STL");
    f.formatName = "stl-ascii";
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::uint64_t lineNo = 0, loops = 0, vertices = 0;
    bool cornersParse = true;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.find('\0') != std::string::npos)
            fail(path, "line " + std::to_string(lineNo) + " contains NUL bytes: binary data, not ASCII STL");
        if (line.find("outer") != std::string::npos || line.find("OUTER") != std::string::npos)
            ++loops;
        std::string_view rest = trim(line);
        const std::string_view key = nextToken(rest);
        if (key == "vertex" || key == "VERTEX") {
            ++vertices;
            glm::dvec3 p;
            const Num n = parse3(rest, p);
            if (n == Num::NonFinite)
                fail(path, "vertex " + std::to_string(vertices) + " (line " + std::to_string(lineNo) +
                               ") is not finite: '" + excerpt(line) + "'");
            if (n == Num::Ok && cornersParse)
                f.stlCorners.push_back(p);
            else
                cornersParse = false;
        }
    }
    if (!cornersParse)
        f.stlCorners.clear();
    f.declaredFaces = std::int64_t(loops);
    f.maxVertices = 3 * loops + 3;
    f.maxFaceIndices = 3 * loops + 3;
}

// ------------------------------------------------------------------- OFF

void checkOff(const std::filesystem::path& path, const std::string& head, MeshFileCheck::Facts& f)
{
    // Header tokens: [ST][C][N][4][n]OFF [BINARY], then (nOFF) dimension,
    // then vertex, face and edge counts; '#' starts a comment.
    std::size_t pos = 0;
    bool comment = false;
    const auto token = [&]() -> std::string_view {
        while (pos < head.size()) {
            const char c = head[pos];
            if (c == '#') {
                comment = true;
                while (pos < head.size() && head[pos] != '\n')
                    ++pos;
            } else if (std::isspace(static_cast<unsigned char>(c))) {
                ++pos;
            } else {
                break;
            }
        }
        const std::size_t s = pos;
        while (pos < head.size() && !std::isspace(static_cast<unsigned char>(head[pos])) && head[pos] != '#')
            ++pos;
        return std::string_view(head).substr(s, pos - s);
    };
    const std::string magic(token());
    if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
        fail(path, "does not start with an OFF keyword (found '" + excerpt(magic) + "')");
    const std::string flags = magic.substr(0, magic.size() - 3);
    const bool homogeneous = flags.find('4') != std::string::npos;
    const bool ndim = !flags.empty() && flags.back() == 'n';
    std::size_t save = pos;
    if (token() == "BINARY") {
        f.binary = true;
        // Skip to the end of the header line; the counts follow in binary.
        while (pos < head.size() && head[pos] != '\n')
            ++pos;
        ++pos;
    } else {
        pos = save;
    }
    f.formatName = f.binary ? "off-binary" : "off-ascii";
    // OpenMesh trusts every face's vertex count (garbage makes it loop for
    // billions of steps), so the whole body is validated below; binary and
    // n-dimensional OFF are not, and are refused.
    if (f.binary)
        fail(path, "is binary OFF, which is not supported; save it as ASCII OFF, PLY or OBJ");
    if (ndim)
        fail(path, "is n-dimensional OFF (nOFF), which is not supported");
    if (!f.binary)
        checkText(path, head, "OFF");
    {
        // OpenMesh reads the counts from the line after the keyword's and
        // ignores the rest of the keyword's line: counts there would be
        // taken from the first vertex, or from nothing (fuzz-meshimport:
        // 'OFF 0 0 1' made it reserve 1 GB).
        const std::size_t eol = std::min(head.find('\n', pos), head.size());
        const std::string_view rest = trim(std::string_view(head).substr(pos, eol - pos));
        if (!rest.empty() && rest[0] != '#')
            fail(path, "has its counts on the OFF keyword's line ('" + excerpt(std::string(rest)) +
                           "'), which OpenMesh's reader skips; put them on the next line");
    }
    std::uint64_t nv = 0, nf = 0;
    const std::string_view tv = token(), tf = token();
    if (!parseCount(tv, nv) || !parseCount(tf, nf))
        fail(path, "OFF header has no valid vertex and face counts (found '" + excerpt(std::string(tv)) + "' '" +
                       excerpt(std::string(tf)) + "')");
    if (nv > kMaxCount || nf > kMaxCount)
        fail(path, "OFF header promises " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                       " faces, more than the 2^32 - 1 supported");
    token(); // edge count, unused
    if (comment)
        fail(path, "has '#' comments inside its OFF header, which OpenMesh's reader misparses; remove them");
    // Smallest possible records: "0 0 0\n" per vertex, "0\n" per face.
    checkFits(path, std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces",
              mulAdd(nv, 6, mulAdd(nf, 2, 0)), f.fileBytes - std::min<std::uint64_t>(pos, f.fileBytes));
    f.declaredFaces = std::int64_t(nf);
    f.declaredVertices = std::int64_t(nv);
    f.maxVertices = nv;
    f.maxFaceIndices = f.fileBytes / 2 + 3;
    // One vertex per line: the coordinates (x y z, or x y z w for 4OFF),
    // then a normal (N), a colour (C, 3 or 4 values) and texture
    // coordinates (ST) as the keyword says. Then one face per line: a count
    // k, k vertex indices, and an optional colour (up to 4 values).
    const bool hasNormal = flags.find('N') != std::string::npos;
    const bool hasColour = flags.find('C') != std::string::npos;
    const bool hasTexture = flags.find("ST") != std::string::npos;
    const std::size_t coords = homogeneous ? 4 : 3;
    const std::size_t minTokens = coords + (hasNormal ? 3 : 0) + (hasColour ? 3 : 0) + (hasTexture ? 2 : 0);
    const std::size_t maxTokens = minTokens + (hasColour ? 1 : 0);
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(pos));
    std::string line;
    std::getline(in, line); // rest of the counts line
    f.doubles.reserve(std::size_t(nv));
    std::uint64_t faces = 0;
    std::vector<double> values;
    while (std::getline(in, line)) {
        std::string_view rest = trim(line);
        if (rest.empty() || rest[0] == '#')
            continue;
        values.clear();
        bool numbers = true;
        for (std::string_view t = nextToken(rest); !t.empty(); t = nextToken(rest)) {
            double v = 0;
            const Num n = parseDouble(t, v);
            if (n == Num::NotNumber)
                numbers = false;
            if (n == Num::NonFinite && f.doubles.size() < nv)
                fail(path,
                     "vertex " + std::to_string(f.doubles.size() + 1) + " is not finite: '" + excerpt(line) + "'");
            values.push_back(v);
        }
        if (f.doubles.size() < nv) {
            if (!numbers || values.size() < minTokens || values.size() > maxTokens)
                fail(path, "vertex " + std::to_string(f.doubles.size() + 1) + " is malformed: '" + excerpt(line) + "'");
            if (homogeneous)
                f.doubles.push_back(glm::dvec3(values[0], values[1], values[2]) / values[3]);
            else
                f.doubles.push_back({values[0], values[1], values[2]});
            continue;
        }
        if (faces == nf)
            break; // trailing data is ignored, as OpenMesh does
        ++faces;
        const bool countOk = numbers && !values.empty() && values[0] >= 0 && values[0] == std::floor(values[0]) &&
                             values[0] + 1 <= double(values.size()) && double(values.size()) <= values[0] + 5;
        if (!countOk)
            fail(path, "face " + std::to_string(faces) + " is malformed: '" + excerpt(line) + "'");
        for (std::size_t k = 1; k <= std::size_t(values[0]); ++k)
            if (!(values[k] >= 0 && values[k] < double(nv) && values[k] == std::floor(values[k])))
                fail(path, "face " + std::to_string(faces) + " refers to vertex " + excerpt(std::to_string(values[k])) +
                               " of " + std::to_string(nv) + ": '" + excerpt(line) + "'");
    }
    if (f.doubles.size() < nv || faces < nf)
        fail(path, "ends after " + std::to_string(f.doubles.size()) + " of " + std::to_string(nv) + " vertices and " +
                       std::to_string(faces) + " of " + std::to_string(nf) + " faces (truncated)");
    f.haveDoubles = !homogeneous;
}

// ------------------------------------------------------------------- PLY

struct PlyProperty {
    std::string name;
    int size = 0;     ///< scalar size, or the list's count size
    int itemSize = 0; ///< list item size; 0 for a scalar
    std::string type; ///< scalar type (or list item type)
};

struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> props;
};

int plyTypeSize(const std::string& t)
{
    static const std::array<std::pair<const char*, int>, 16> types{{{"char", 1},
                                                                    {"uchar", 1},
                                                                    {"int8", 1},
                                                                    {"uint8", 1},
                                                                    {"short", 2},
                                                                    {"ushort", 2},
                                                                    {"int16", 2},
                                                                    {"uint16", 2},
                                                                    {"int", 4},
                                                                    {"uint", 4},
                                                                    {"int32", 4},
                                                                    {"uint32", 4},
                                                                    {"float", 4},
                                                                    {"float32", 4},
                                                                    {"double", 8},
                                                                    {"float64", 8}}};
    for (const auto& [n, s] : types)
        if (t == n)
            return s;
    return 0;
}

double plyDecode(const char* p, const std::string& type, bool swap)
{
    const int size = plyTypeSize(type);
    unsigned char b[8];
    std::memcpy(b, p, std::size_t(size));
    if (swap)
        std::reverse(b, b + size);
    const auto as = [&](auto v) {
        std::memcpy(&v, b, sizeof v);
        return double(v);
    };
    if (type == "char" || type == "int8")
        return as(std::int8_t{});
    if (type == "uchar" || type == "uint8")
        return as(std::uint8_t{});
    if (type == "short" || type == "int16")
        return as(std::int16_t{});
    if (type == "ushort" || type == "uint16")
        return as(std::uint16_t{});
    if (type == "int" || type == "int32")
        return as(std::int32_t{});
    if (type == "uint" || type == "uint32")
        return as(std::uint32_t{});
    if (type == "float" || type == "float32")
        return as(float{});
    return as(double{});
}

void checkPly(const std::filesystem::path& path, const std::string& head, MeshFileCheck::Facts& f)
{
    checkText(path, head.substr(0, std::min<std::size_t>(head.size(), 16)), "PLY");
    if (head.compare(0, 3, "ply") != 0)
        fail(path, "does not start with 'ply'");
    // OpenMesh reads the header token by token and never stops before an
    // 'end_header' token (at the end of the file it loops for ever), so
    // one must be there, delimited by whitespace.
    const auto isSpace = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    std::size_t end = 0;
    while ((end = head.find("end_header", end)) != std::string::npos) {
        const bool before = end > 0 && isSpace(head[end - 1]);
        const bool after = end + 10 == head.size() || isSpace(head[end + 10]);
        if (before && after)
            break;
        ++end;
    }
    if (end == std::string::npos)
        fail(path, "has no 'end_header' line in its first " + std::to_string(kHeadBytes) +
                       " bytes (truncated or corrupt header)");
    std::size_t bodyStart = head.find('\n', end);
    bodyStart = bodyStart == std::string::npos ? head.size() : bodyStart + 1;
    checkText(path, head.substr(0, end), "PLY header");

    {
        // OpenMesh reads the header as a stream of tokens and loops for ever
        // on one it cannot parse (a version that is not a number, say), so
        // every line must have exactly the tokens it expects.
        const std::size_t lineStart = head.rfind('\n', end == 0 ? 0 : end - 1);
        const std::size_t lineEnd = std::min(head.find('\n', end), head.size());
        const std::size_t from = lineStart == std::string::npos ? 0 : lineStart + 1;
        if (trim(std::string_view(head).substr(from, lineEnd - from)) != "end_header")
            fail(path, "PLY 'end_header' is not on a line of its own");
    }
    std::vector<PlyElement> elements;
    std::string format;
    std::string_view text(head.data(), end);
    std::size_t lineNo = 0;
    while (!text.empty()) {
        const std::size_t nl = std::min(text.find('\n'), text.size());
        std::string_view line = trim(text.substr(0, nl));
        text.remove_prefix(std::min(nl + 1, text.size()));
        ++lineNo;
        std::size_t tokens = 0;
        for (std::string_view rest = line; !nextToken(rest).empty();)
            ++tokens;
        const std::string_view key = nextToken(line);
        const auto expect = [&](bool ok) {
            if (!ok)
                fail(path, "PLY header line " + std::to_string(lineNo) + " is malformed: '" +
                               excerpt(std::string(key) + std::string(line)) + "'");
        };
        if (lineNo == 1) {
            expect(key == "ply" && tokens == 1);
        } else if (key.empty() || key == "comment" || key == "obj_info") {
            // free text (an empty line only separates tokens)
        } else if (key == "format") {
            expect(tokens == 3);
            format = std::string(nextToken(line));
            // PLY has one version, 1.0; OpenMesh reads it as a float and
            // loops for ever on one that does not fit (fuzz-meshimport).
            const std::string_view v = nextToken(line);
            double version = 0;
            if (parseDouble(v, version) != Num::Ok || version != 1.0)
                fail(path, "PLY format version '" + excerpt(std::string(v)) + "' is not 1.0, the only PLY version");
        } else if (key == "element") {
            expect(tokens == 3);
            PlyElement e;
            e.name = std::string(nextToken(line));
            const std::string_view c = nextToken(line);
            if (!parseCount(c, e.count))
                fail(path, "PLY element '" + e.name + "' has an invalid count '" + excerpt(std::string(c)) + "'");
            if (e.count > kMaxCount)
                fail(path, "PLY header promises " + std::to_string(e.count) + " '" + e.name +
                               "' elements, more than the 2^32 - 1 supported");
            elements.push_back(e);
        } else if (key == "property") {
            expect(tokens == 3 || tokens == 5);
            if (elements.empty())
                fail(path, "PLY property before any element (header line " + std::to_string(lineNo) + ")");
            PlyProperty p;
            std::string t(nextToken(line));
            if (t == "list") {
                p.size = plyTypeSize(std::string(nextToken(line)));
                p.type = std::string(nextToken(line));
                p.itemSize = plyTypeSize(p.type);
                if (p.size == 0 || p.itemSize == 0)
                    fail(path, "PLY list property with an unknown type (header line " + std::to_string(lineNo) + ")");
            } else {
                p.type = t;
                p.size = plyTypeSize(t);
                if (p.size == 0)
                    fail(path, "PLY property type '" + excerpt(t) + "' is unknown (header line " +
                                   std::to_string(lineNo) + ")");
            }
            p.name = std::string(nextToken(line));
            expect(tokens == (p.itemSize ? 5u : 3u));
            elements.back().props.push_back(p);
        } else {
            fail(path, "PLY header line " + std::to_string(lineNo) + " has an unknown keyword '" +
                           excerpt(std::string(key)) + "'");
        }
    }
    // Each element once, each with properties: an element of none would
    // cost nothing in the size check below however many it declares
    // (fuzz-meshimport: a second, empty 'vertex' element of 2e8 items).
    for (std::size_t i = 0; i < elements.size(); ++i) {
        const PlyElement& e = elements[i];
        if (e.props.empty() && e.count > 0)
            fail(path, "PLY element '" + excerpt(e.name) + "' declares " + std::to_string(e.count) +
                           " items but no properties");
        for (std::size_t j = 0; j < i; ++j)
            if (elements[j].name == e.name)
                fail(path, "PLY header declares the element '" + excerpt(e.name) + "' twice");
    }
    const bool ascii = format == "ascii";
    const bool little = format == "binary_little_endian";
    if (!ascii && !little && format != "binary_big_endian")
        fail(path, "PLY format '" + excerpt(format) + "' is not ascii, binary_little_endian or binary_big_endian");
    f.binary = !ascii;
    f.formatName = ascii ? "ply-ascii" : "ply-binary";

    // Smallest possible body: ASCII needs two characters per value, binary
    // the scalar sizes (lists with zero items).
    std::uint64_t need = 0;
    std::string promise;
    const PlyElement* vertex = nullptr;
    for (const PlyElement& e : elements) {
        std::uint64_t per = 0;
        for (const PlyProperty& p : e.props)
            per += ascii ? 2 : std::uint64_t(p.size);
        need = mulAdd(e.count, per, need);
        promise += (promise.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
        if (e.name == "vertex")
            vertex = &e;
        if (e.name == "face")
            f.declaredFaces = std::int64_t(e.count);
    }
    if (!vertex)
        fail(path, "PLY header declares no 'vertex' element");
    checkFits(path, promise, need, f.fileBytes - std::min<std::uint64_t>(bodyStart, f.fileBytes));
    f.maxVertices = vertex->count;
    f.declaredVertices = std::int64_t(vertex->count);
    f.maxFaceIndices = f.fileBytes + 3;

    // Walk the whole body, element by element, as OpenMesh will: its
    // readers trust every list count (a garbage count makes them loop for
    // billions of steps), so each one must fit in what is left of the file.
    // Positions are kept in double on the way.
    std::string body;
    {
        std::ifstream in(path, std::ios::binary);
        in.seekg(std::streamoff(bodyStart));
        body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const bool swap = !ascii && !little; // little-endian host
    std::size_t at = 0;
    const auto token = [&]() -> std::string_view {
        while (at < body.size() && std::isspace(static_cast<unsigned char>(body[at])))
            ++at;
        const std::size_t s0 = at;
        while (at < body.size() && !std::isspace(static_cast<unsigned char>(body[at])))
            ++at;
        return std::string_view(body).substr(s0, at - s0);
    };
    const auto where = [&](const PlyElement& e, std::uint64_t i) {
        return "PLY " + e.name + " " + std::to_string(i + 1) + " of " + std::to_string(e.count);
    };
    const auto maxCount = [](const PlyProperty& p) -> double {
        return p.size == 1 ? 255.0 : p.size == 2 ? 65535.0 : 4294967295.0;
    };
    f.doubles.reserve(std::size_t(vertex->count));
    for (const PlyElement& e : elements) {
        const bool isVertex = &e == vertex;
        for (std::uint64_t i = 0; i < e.count; ++i) {
            glm::dvec3 p{0.0};
            for (const PlyProperty& prop : e.props) {
                double v = 0.0;
                std::uint64_t items = 0;
                if (ascii) {
                    const std::string_view t = token();
                    if (t.empty())
                        fail(path, where(e, i) + " is missing: the file ends early");
                    const Num n = parseDouble(t, v);
                    if (n == Num::NotNumber)
                        fail(path, where(e, i) + " has '" + excerpt(std::string(t)) + "' where a number belongs");
                    if (n == Num::NonFinite && isVertex)
                        fail(path, "vertex " + std::to_string(i + 1) + " is not finite");
                    if (prop.itemSize) {
                        if (!(v >= 0 && v <= maxCount(prop) && v == std::floor(v)))
                            fail(path, where(e, i) + " has an invalid list length '" + excerpt(std::string(t)) + "'");
                        items = std::uint64_t(v);
                        for (std::uint64_t k = 0; k < items; ++k) {
                            double item = 0;
                            const std::string_view it = token();
                            if (parseDouble(it, item) != Num::Ok)
                                fail(path, where(e, i) + " has a bad list entry '" + excerpt(std::string(it)) + "'");
                        }
                    }
                } else {
                    if (at + std::size_t(prop.size) > body.size())
                        fail(path, where(e, i) + " is missing: the file ends early");
                    if (prop.itemSize) {
                        const double c = plyDecode(body.data() + at,
                                                   prop.size == 1   ? "uchar"
                                                   : prop.size == 2 ? "ushort"
                                                                    : "uint",
                                                   swap);
                        items = std::uint64_t(c);
                        at += std::size_t(prop.size);
                        if (mulAdd(items, std::uint64_t(prop.itemSize), at) > body.size())
                            fail(path, where(e, i) + " has a list of " + std::to_string(items) +
                                           " entries, more than the rest of the file holds");
                        at += std::size_t(items * std::uint64_t(prop.itemSize));
                        continue;
                    }
                    v = plyDecode(body.data() + at, prop.type, swap);
                    at += std::size_t(prop.size);
                    if (isVertex && !std::isfinite(v) && (prop.name == "x" || prop.name == "y" || prop.name == "z"))
                        fail(path, "vertex " + std::to_string(i + 1) + " is not finite");
                }
                if (isVertex) {
                    if (prop.name == "x")
                        p.x = v;
                    else if (prop.name == "y")
                        p.y = v;
                    else if (prop.name == "z")
                        p.z = v;
                }
            }
            if (isVertex)
                f.doubles.push_back(p);
        }
    }
    f.haveDoubles = true;
}

// -------------------------------------------------------------------- OM

/// Little-endian integer of `size` bytes at p, sign-extended when `isSigned`.
std::int64_t readInt(const unsigned char* p, int size, bool isSigned)
{
    std::uint64_t v = 0;
    for (int i = 0; i < size; ++i)
        v |= std::uint64_t(p[i]) << (8 * i);
    if (isSigned && size < 8 && (v >> (8 * size - 1)) & 1u)
        v |= ~std::uint64_t{0} << (8 * size);
    return std::int64_t(v);
}

void checkOm(const std::filesystem::path& path, const std::string& head, MeshFileCheck::Facts& f)
{
    f.binary = true;
    f.formatName = "om";
    if (f.fileBytes < 16)
        fail(path, "is " + std::to_string(f.fileBytes) + " bytes, shorter than an OM header (16)");
    if (head[0] != 'O' || head[1] != 'M')
        fail(path, "does not start with the OM magic 'OM'");
    const char meshType = head[2];
    if (meshType != 'T' && meshType != 'Q' && meshType != 'P')
        fail(path, "OM header has an unknown mesh type");
    const auto version = static_cast<unsigned char>(head[3]);
    const bool halfedges = version >= (2u << 5); // format 2.0 stores halfedge connectivity
    std::uint32_t n[3];
    std::memcpy(n, head.data() + 4, sizeof n);
    const std::uint64_t nv = n[0], nf = n[1], ne = n[2];
    // At least a float position per vertex, one byte per face, and (2.0 and
    // later) six one-byte indices per edge.
    checkFits(path,
              std::to_string(nv) + " vertices, " + std::to_string(nf) + " faces and " + std::to_string(ne) + " edges",
              mulAdd(nv, 12, mulAdd(nf, 1, mulAdd(ne, halfedges ? 6 : 0, 16))), f.fileBytes);
    f.declaredFaces = std::int64_t(nf);
    f.declaredVertices = std::int64_t(nv);
    f.maxVertices = nv;
    f.maxFaceIndices = f.fileBytes;

    // Walk every chunk and check every connectivity index before OpenMesh
    // sees the file: its OM reader trusts them (out-of-range handles are
    // written straight into its arrays) and crashes on garbage property
    // names. Named and custom properties are refused.
    std::vector<unsigned char> b(f.fileBytes);
    {
        std::ifstream in(path, std::ios::binary);
        in.read(reinterpret_cast<char*>(b.data()), std::streamsize(b.size()));
        if (std::uint64_t(in.gcount()) != f.fileBytes)
            throw Error(Error::Kind::Io, MeshFileCheck::quoted(path) + "cannot be read");
    }
    const std::uint64_t nh = 2 * ne;
    const auto bad = [&](const std::string& why) { fail(path, "OM file is corrupt: " + why); };
    std::uint64_t pos = 16;
    bool positions = false;
    int chunk = 0;
    while (true) {
        ++chunk;
        if (pos + 2 > b.size())
            bad("it ends without the closing chunk");
        const unsigned h = unsigned(b[pos]) | (unsigned(b[pos + 1]) << 8);
        pos += 2;
        const unsigned named = (h >> 1) & 1u, entity = (h >> 2) & 7u, type = (h >> 5) & 15u, isSigned = (h >> 9) & 1u,
                       isFloat = (h >> 10) & 1u, dim = (h >> 11) & 7u, bits = (h >> 14) & 3u;
        if (entity == 7)
            break; // sentinel
        if (named || type == 6 || entity == 1)
            fail(path,
                 "OM chunk " + std::to_string(chunk) + " holds a named or custom property, which is not supported");
        std::uint64_t count;
        switch (entity) {
        case 0:
            count = nv;
            break;
        case 2:
            count = nf;
            break;
        case 4:
            count = ne;
            break;
        case 6:
            count = nh;
            break;
        default:
            bad("chunk " + std::to_string(chunk) + " has an unknown entity");
        }
        if (type == 7) {
            // Connectivity: indices of 1, 2, 4 or 8 bytes.
            const int size = 1 << bits;
            std::uint64_t values = count;
            if (entity == 6)
                values = ne * 6;
            else if (entity == 2 && !halfedges)
                values = 0; // old face lists: walked below
            if (entity == 4)
                bad("chunk " + std::to_string(chunk) + " is edge connectivity");
            if (entity == 2 && !halfedges) {
                const unsigned valence = meshType == 'T' ? 3 : meshType == 'Q' ? 4 : 0;
                for (std::uint64_t face = 0; face < nf; ++face) {
                    std::uint64_t k = valence;
                    if (!valence) {
                        if (pos + 2 > b.size())
                            bad("face list is truncated");
                        k = std::uint64_t(readInt(&b[pos], 2, false));
                        pos += 2;
                    }
                    if (pos + k * std::uint64_t(size) > b.size())
                        bad("face list is truncated");
                    for (std::uint64_t j = 0; j < k; ++j, pos += std::uint64_t(size))
                        if (std::uint64_t(readInt(&b[pos], size, false)) >= nv)
                            bad("face " + std::to_string(face + 1) + " refers to a missing vertex");
                }
                continue;
            }
            if (mulAdd(values, std::uint64_t(size), pos) > b.size())
                bad("connectivity chunk " + std::to_string(chunk) + " is truncated");
            for (std::uint64_t j = 0; j < values; ++j) {
                const std::int64_t v = readInt(&b[pos + j * std::uint64_t(size)], size, true);
                bool ok;
                if (entity == 0)
                    ok = v >= -1 && v < std::int64_t(nh); // outgoing halfedge (or none)
                else if (entity == 2)
                    ok = v >= 0 && v < std::int64_t(nh); // a halfedge of the face
                else if (j % 3 == 0)
                    ok = v >= 0 && v < std::int64_t(nh); // next halfedge
                else if (j % 3 == 1)
                    ok = v >= 0 && v < std::int64_t(nv); // target vertex
                else
                    ok = v >= -1 && v < std::int64_t(nf); // face (or boundary)
                if (!ok)
                    bad("connectivity index " + std::to_string(v) + " in chunk " + std::to_string(chunk) +
                        " is out of range");
            }
            pos += values * std::uint64_t(size);
            continue;
        }
        // Only the layouts OpenMesh's reader restores as they are declared
        // (it asserts on others, or reads a fixed size whatever the header).
        const bool float32 = isFloat && bits == 0, uchar = !isFloat && bits == 0;
        bool known = false;
        if (type == 0)
            known = entity == 0 && isFloat && bits <= 1 && dim == 2; // positions, float or double
        else if (type == 1)
            known = (entity == 0 || entity == 2) && float32 && dim == 2; // normals
        else if (type == 2)
            known = (entity == 0 || entity == 6) && float32 && dim == 1; // texture coordinates
        else if (type == 3)
            known = uchar && dim == 0; // status
        else if (type == 4)
            known = (entity == 0 || entity == 2) && uchar && dim == 2; // colours
        if (!known)
            fail(path, "OM chunk " + std::to_string(chunk) + " has a layout this importer does not read");
        if (entity == 0 && type == 0)
            positions = true;
        const int scalar = isFloat ? (bits == 0 ? 4 : bits == 1 ? 8 : 16) : (1 << bits);
        (void)isSigned;
        const std::uint64_t bytes = mulAdd(count, std::uint64_t(dim + 1) * std::uint64_t(scalar), 0);
        if (mulAdd(1, bytes, pos) > b.size())
            bad("chunk " + std::to_string(chunk) + " is truncated");
        if (entity == 0 && type == 0) {
            for (std::uint64_t v = 0; v < nv; ++v)
                for (int k = 0; k < 3; ++k) {
                    double x;
                    if (bits == 0) {
                        float fl;
                        std::memcpy(&fl, &b[pos + (v * 3 + std::uint64_t(k)) * 4], 4);
                        x = fl;
                    } else {
                        std::memcpy(&x, &b[pos + (v * 3 + std::uint64_t(k)) * 8], 8);
                    }
                    if (!std::isfinite(x))
                        fail(path, "vertex " + std::to_string(v + 1) + " is not finite");
                }
        }
        pos += bytes;
    }
    if (!positions && nv > 0)
        bad("there are no vertex positions");
}

} // namespace

std::string MeshFileCheck::quoted(const std::filesystem::path& path)
{
    std::string s(1, '\'');
    s += path.string();
    s += "': ";
    return s;
}

MeshFileCheck::Facts MeshFileCheck::check(const std::filesystem::path& path)
{
    Facts f;
    const std::string ext = lower(path.extension().string());
    if (ext == ".obj")
        f.format = Format::Obj, f.formatName = "obj";
    else if (ext == ".off")
        f.format = Format::Off;
    else if (ext == ".stl")
        f.format = Format::Stl;
    else if (ext == ".ply")
        f.format = Format::Ply;
    else if (ext == ".om")
        f.format = Format::Om;
    else
        throw Error(Error::Kind::Format,
                    quoted(path) + "unsupported mesh format '" + ext + "' (supported: .obj .off .stl .ply .om)");
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
        throw Error(Error::Kind::Io, quoted(path) + "no such file");
    if (!std::filesystem::is_regular_file(status))
        throw Error(Error::Kind::Io, quoted(path) + "is not a regular file");
    f.fileBytes = std::filesystem::file_size(path, ec);
    if (ec)
        throw Error(Error::Kind::Io, quoted(path) + "cannot read its size: " + ec.message());
    if (f.fileBytes == 0)
        fail(path, "is empty");
    const std::string head = readHead(path, f.fileBytes);
    if (head.size() != std::min<std::uint64_t>(f.fileBytes, kHeadBytes))
        throw Error(Error::Kind::Io, quoted(path) + "cannot be read");
    switch (f.format) {
    case Format::Obj:
        checkText(path, head, "OBJ");
        checkObj(path, f);
        break;
    case Format::Stl:
        checkStl(path, head, f);
        break;
    case Format::Off:
        checkOff(path, head, f);
        break;
    case Format::Ply:
        checkPly(path, head, f);
        break;
    case Format::Om:
        checkOm(path, head, f);
        break;
    }
    f.maxFaces = f.declaredFaces >= 0 ? std::uint64_t(f.declaredFaces) : f.maxFaceIndices / 3 + 1;
    return f;
}

} // namespace voxtree
