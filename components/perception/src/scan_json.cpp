// A small strict JSON reader for scan files: recursive descent into a tiny value tree.
#include "berth/perception/scan_json.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

namespace berth::perception {
namespace {

struct Value {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  double number = 0.0;
  bool boolean = false;
  std::string string;
  std::vector<Value> array;
  struct Member;  // a named type: std::pair<std::string, Value> here is an incomplete type for clang
  std::vector<Member> object;
};
struct Value::Member {
  Member(std::string k, Value v) : first(std::move(k)), second(std::move(v)) {}
  std::string first;
  Value second;
};

const char* kindName(Value::Kind k) {
  switch (k) {
    case Value::Kind::Null: return "null";
    case Value::Kind::Bool: return "a boolean";
    case Value::Kind::Number: return "a number";
    case Value::Kind::String: return "a string";
    case Value::Kind::Array: return "an array";
    case Value::Kind::Object: return "an object";
  }
  return "?";
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& origin) : s_(text), origin_(origin) {}

  Value document() {
    Value v = value(0);
    ws();
    if (i_ != s_.size()) fail("unexpected text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    std::size_t line = 1, col = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw ScanFileError(origin_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": malformed JSON: " + what);
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool literal(const char* lit) {
    const std::string l(lit);
    if (s_.compare(i_, l.size(), l) == 0) {
      i_ += l.size();
      return true;
    }
    return false;
  }
  Value value(int depth) {
    if (depth > 64) fail("nesting too deep");
    ws();
    if (i_ >= s_.size()) fail("unexpected end of input, expected a value");
    Value v;
    const char c = s_[i_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') {
      v.kind = Value::Kind::String;
      v.string = str();
      return v;
    }
    if (literal("null")) return v;
    if (literal("true")) {
      v.kind = Value::Kind::Bool;
      v.boolean = true;
      return v;
    }
    if (literal("false")) {
      v.kind = Value::Kind::Bool;
      return v;
    }
    if (c == '-' || (c >= '0' && c <= '9')) return number();
    fail(std::string("unexpected character '") + c + "'");
  }
  /// At '{': the members, each value one level deeper.
  Value object(int depth) {
    Value v;
    v.kind = Value::Kind::Object;
    ++i_;
    ws();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return v;
    }
    for (;;) {
      ws();
      if (i_ >= s_.size() || s_[i_] != '"') fail("expected a string key");
      std::string key = str();
      ws();
      if (i_ >= s_.size() || s_[i_] != ':') fail("expected ':' after key \"" + key + "\"");
      ++i_;
      v.object.emplace_back(std::move(key), value(depth + 1));
      ws();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return v;
      }
      fail("expected ',' or '}' in an object");
    }
  }
  /// At '[': the elements, one level deeper.
  Value array(int depth) {
    Value v;
    v.kind = Value::Kind::Array;
    ++i_;
    ws();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return v;
    }
    for (;;) {
      v.array.push_back(value(depth + 1));
      ws();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return v;
      }
      fail("expected ',' or ']' in an array");
    }
  }
  /// At '-' or a digit: the number, read in the classic locale.
  Value number() {
    Value v;
    const std::size_t start = i_;
    if (s_[i_] == '-') ++i_;
    while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' || s_[i_] == 'e' ||
                              s_[i_] == 'E' || s_[i_] == '+' || s_[i_] == '-')) {
      ++i_;
    }
    const std::string tok = s_.substr(start, i_ - start);
    std::istringstream is(tok);
    is.imbue(std::locale::classic());
    double d = 0.0;
    is >> d;
    if (is.fail() || !is.eof()) {
      i_ = start;
      fail("bad number '" + tok + "'");
    }
    v.kind = Value::Kind::Number;
    v.number = d;
    return v;
  }
  std::string str() {
    ++i_;  // opening quote
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        ++i_;
        if (i_ >= s_.size()) break;
        const char e = s_[i_];
        if (e == 'u') {
          i_ += 4;  // keep it simple: \uXXXX is accepted but not decoded
          out += '?';
        } else {
          out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        }
        ++i_;
        continue;
      }
      out += s_[i_++];
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }

  const std::string& s_;
  const std::string& origin_;
  std::size_t i_ = 0;
};

}  // namespace

ScanData parseScanJson(const std::string& text, const std::string& origin) {
  const Value doc = Parser(text, origin).document();
  if (doc.kind != Value::Kind::Object) {
    throw ScanFileError(origin + ": expected a JSON object {\"angle_min\", \"angle_increment\", \"range_max\", \"ranges\"}, got " +
                        kindName(doc.kind));
  }
  auto find = [&](const std::string& key) -> const Value* {
    for (const auto& kv : doc.object) {
      if (kv.first == key) return &kv.second;
    }
    return nullptr;
  };
  auto number = [&](const std::string& key, bool required, double def, const std::string& expected) {
    const Value* v = find(key);
    if (!v) {
      if (required) throw ScanFileError(origin + ": missing field '" + key + "': expected " + expected);
      return def;
    }
    if (v->kind != Value::Kind::Number || !std::isfinite(v->number)) {
      throw ScanFileError(origin + ": field '" + key + "' is " + kindName(v->kind) + ": expected " + expected);
    }
    return v->number;
  };
  ScanData d;
  d.angle_min = number("angle_min", true, 0.0, "a number (rad)");
  d.angle_increment = number("angle_increment", true, 0.0, "a non-zero number (rad)");
  {
    ScanView geometry;
    geometry.angle_min = d.angle_min;
    geometry.angle_increment = d.angle_increment;
    if (auto problem = scanGeometryProblem(geometry)) throw ScanFileError(origin + ": field " + *problem);
  }
  d.range_max = number("range_max", false, std::numeric_limits<double>::infinity(), "a positive number (m)");
  if (!(d.range_max > 0.0)) throw ScanFileError(origin + ": field 'range_max' must be positive: expected a positive number (m)");
  d.range_min = number("range_min", false, 0.0, "a number >= 0 (m)");
  if (d.range_min < 0.0) throw ScanFileError(origin + ": field 'range_min' is negative: expected a number >= 0 (m)");
  const Value* r = find("ranges");
  if (!r) throw ScanFileError(origin + ": missing field 'ranges': expected an array of numbers or null");
  if (r->kind != Value::Kind::Array) {
    throw ScanFileError(origin + ": field 'ranges' is " + kindName(r->kind) + ": expected an array of numbers or null");
  }
  if (r->array.size() > 1000000) throw ScanFileError(origin + ": field 'ranges' has more than 1000000 elements");
  d.ranges.reserve(r->array.size());
  for (std::size_t i = 0; i < r->array.size(); ++i) {
    const Value& e = r->array[i];
    if (e.kind == Value::Kind::Null) {
      d.ranges.push_back(std::numeric_limits<float>::infinity());
    } else if (e.kind == Value::Kind::Number) {
      d.ranges.push_back(static_cast<float>(e.number));
    } else {
      throw ScanFileError(origin + ": field 'ranges'[" + std::to_string(i) + "] is " + kindName(e.kind) +
                          ": expected a number (m) or null (no return)");
    }
  }
  return d;
}

ScanData readScanJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScanFileError(path + ": cannot open scan file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseScanJson(ss.str(), path);
}

}  // namespace berth::perception
