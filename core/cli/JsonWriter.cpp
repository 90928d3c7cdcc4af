#include "JsonWriter.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace voxtree::cli {

void JsonWriter::separate()
{
    if (mAfterKey) {
        mAfterKey = false;
        return;
    }
    if (!mFirst.empty()) {
        if (!mFirst.back())
            mOut += ", ";
        mFirst.back() = false;
    }
}

JsonWriter& JsonWriter::beginObject()
{
    separate();
    mOut += '{';
    mFirst.push_back(true);
    return *this;
}

JsonWriter& JsonWriter::endObject()
{
    mOut += '}';
    mFirst.pop_back();
    return *this;
}

JsonWriter& JsonWriter::beginArray()
{
    separate();
    mOut += '[';
    mFirst.push_back(true);
    return *this;
}

JsonWriter& JsonWriter::endArray()
{
    mOut += ']';
    mFirst.pop_back();
    return *this;
}

JsonWriter& JsonWriter::key(std::string_view k)
{
    value(k);
    mOut += ": ";
    mAfterKey = true;
    return *this;
}

JsonWriter& JsonWriter::value(std::string_view s)
{
    separate();
    mOut += '"';
    for (const char c : s) {
        switch (c) {
        case '"':
            mOut += "\\\"";
            break;
        case '\\':
            mOut += "\\\\";
            break;
        case '\n':
            mOut += "\\n";
            break;
        case '\r':
            mOut += "\\r";
            break;
        case '\t':
            mOut += "\\t";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
                mOut += buf;
            } else {
                mOut += c;
            }
        }
    }
    mOut += '"';
    return *this;
}

JsonWriter& JsonWriter::value(bool b)
{
    separate();
    mOut += b ? "true" : "false";
    return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v)
{
    separate();
    mOut += std::to_string(v);
    return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t v)
{
    separate();
    mOut += std::to_string(v);
    return *this;
}

JsonWriter& JsonWriter::value(double v)
{
    separate();
    if (!std::isfinite(v)) {
        mOut += "null"; // JSON has no NaN or infinity
        return *this;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v); // shortest form that reads back exactly
    mOut.append(buf, r.ptr);
    return *this;
}

JsonWriter& JsonWriter::null()
{
    separate();
    mOut += "null";
    return *this;
}

} // namespace voxtree::cli
