// A minimal writer for one flat JSON object, by hand so the sim needs no JSON dependency.
// Numbers use a fixed printf format, so identical values give identical bytes; non-finite
// numbers are written as null.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace berth {

class JsonObjectWriter {
 public:
  JsonObjectWriter& number(const char* key, double v, int decimals = 6) {
    this->key(key);
    if (!std::isfinite(v)) {
      out_ += "null";
      return *this;
    }
    if (v == 0.0) v = 0.0;  // no "-0.000000"
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    out_ += buf;
    return *this;
  }
  JsonObjectWriter& integer(const char* key, std::int64_t v) {
    this->key(key);
    out_ += std::to_string(v);
    return *this;
  }
  JsonObjectWriter& boolean(const char* key, bool v) {
    this->key(key);
    out_ += v ? "true" : "false";
    return *this;
  }
  JsonObjectWriter& string(const char* key, const std::string& v) {
    this->key(key);
    out_ += '"';
    for (const char c : v) {
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
        out_ += buf;
      } else {
        out_ += c;
      }
    }
    out_ += '"';
    return *this;
  }
  /// A value that is already JSON (a nested object).
  JsonObjectWriter& raw(const char* key, const std::string& json) {
    this->key(key);
    out_ += json;
    return *this;
  }
  std::string str() const { return out_ + "}"; }

 private:
  void key(const char* k) {
    out_ += first_ ? "" : ",";
    first_ = false;
    out_ += '"';
    out_ += k;
    out_ += "\":";
  }
  std::string out_ = "{";
  bool first_ = true;
};

}  // namespace berth
