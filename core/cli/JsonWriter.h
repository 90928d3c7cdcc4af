#pragma once
// A minimal streaming JSON writer for the command line's --json output:
// objects, arrays, strings (escaped), integers and doubles (round-trip
// precision). Keys and values are written in call order.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace voxtree::cli {

class JsonWriter {
public:
    JsonWriter& beginObject();
    JsonWriter& endObject();
    JsonWriter& beginArray();
    JsonWriter& endArray();
    JsonWriter& key(std::string_view k);
    JsonWriter& value(std::string_view s);
    JsonWriter& value(const char* s) { return value(std::string_view(s)); }
    JsonWriter& value(bool b);
    JsonWriter& value(std::int64_t v);
    JsonWriter& value(std::uint64_t v);
    JsonWriter& value(int v) { return value(std::int64_t(v)); }
    JsonWriter& value(double v);
    JsonWriter& null();

    const std::string& str() const { return mOut; }

private:
    void separate();
    std::string mOut;
    std::vector<bool> mFirst; ///< per open container: nothing written yet
    bool mAfterKey = false;
};

} // namespace voxtree::cli
