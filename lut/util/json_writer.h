#pragma once
// A small JSON writer for the project's reports (bench results, checks, status files): objects,
// arrays, strings (escaped per RFC 8259), booleans, integers and doubles printed with a stated
// number of significant digits (%.*g; a non-finite double is written as null, which JSON
// requires). Header-only, standard library only, so that every layer (the firmware included)
// writes JSON the same way.
//
// Layout: objects on one line ({"a": 1, "b": true}); an array or object opened with
// one_per_line = true puts each element (or key) on a line of its own, indented by two spaces:
//   [
//     {"name": "default", "samples_per_s": 2.1e+08},
//     {"name": "rank-1", "samples_per_s": 1.9e+08}
//   ]
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace brdf::util {

class JsonWriter {
 public:
  JsonWriter() = default;

  JsonWriter& begin_object(bool one_per_line = false) { return open('{', one_per_line); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array(bool one_per_line = false) { return open('[', one_per_line); }
  JsonWriter& end_array() { return close(']'); }

  // The key of the next value inside an object.
  JsonWriter& key(std::string_view name) {
    if (stack_.empty() || stack_.back().bracket != '{')
      throw std::logic_error("JsonWriter: a key outside an object");
    separate();
    quote(name);
    out_ += ": ";
    key_pending_ = true;
    return *this;
  }

  JsonWriter& value(std::string_view s) {
    before_value();
    quote(s);
    return *this;
  }
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(bool b) {
    before_value();
    out_ += b ? "true" : "false";
    return *this;
  }
  JsonWriter& value(long long i) {
    before_value();
    out_ += std::to_string(i);
    return *this;
  }
  JsonWriter& value(int i) { return value(static_cast<long long>(i)); }
  JsonWriter& value(long i) { return value(static_cast<long long>(i)); }
  JsonWriter& value(unsigned i) { return value(static_cast<long long>(i)); }
  JsonWriter& value(unsigned long i) {
    before_value();
    out_ += std::to_string(i);
    return *this;
  }
  // A double with `significant` significant digits (17 round-trips any double).
  JsonWriter& value(double v, int significant = 17) {
    before_value();
    if (!std::isfinite(v)) {
      out_ += "null";
      return *this;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", significant, v);
    out_ += buf;
    return *this;
  }

  // key(name).value(v) in one call.
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }
  JsonWriter& field(std::string_view name, double v, int significant) {
    key(name);
    return value(v, significant);
  }

  // The document, with a final newline; only once every object and array is closed.
  std::string str() const {
    if (!stack_.empty()) throw std::logic_error("JsonWriter: unclosed object or array");
    return out_ + "\n";
  }

 private:
  struct Level {
    char bracket;
    bool one_per_line;
    bool empty = true;
  };

  JsonWriter& open(char bracket, bool one_per_line) {
    before_value();
    out_ += bracket;
    stack_.push_back({bracket, one_per_line});
    return *this;
  }
  JsonWriter& close(char bracket) {
    if (stack_.empty() || (stack_.back().bracket == '{') != (bracket == '}'))
      throw std::logic_error("JsonWriter: mismatched close");
    const Level level = stack_.back();
    stack_.pop_back();
    if (level.one_per_line && !level.empty) out_ += "\n";
    out_ += bracket;
    return *this;
  }
  // The separator before an element of the innermost array or a key of the innermost object.
  void separate() {
    Level& level = stack_.back();
    if (!level.empty) out_ += level.one_per_line ? "," : ", ";
    if (level.one_per_line) out_ += "\n  ";
    level.empty = false;
  }
  void before_value() {
    if (key_pending_) {
      key_pending_ = false;
      return;
    }
    if (stack_.empty()) {
      if (!out_.empty()) throw std::logic_error("JsonWriter: two top-level values");
      return;
    }
    if (stack_.back().bracket == '{') throw std::logic_error("JsonWriter: a value without a key");
    separate();
  }
  void quote(std::string_view s) {
    out_ += '"';
    for (const char c : s) {
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
            out_ += buf;
          } else {
            out_ += c;
          }
      }
    }
    out_ += '"';
  }

  std::string out_;
  std::vector<Level> stack_;
  bool key_pending_ = false;
};

}  // namespace brdf::util
