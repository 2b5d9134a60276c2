// catf's one JSON writer: every --json answer, the model files' information and the training's
// resume state are written through it. Keys stay in the order they are written; a number is its
// shortest round-trip text (0.5, 3, 1e-07; csv::append_number), null when not finite; strings are
// escaped one way (quotes, backslashes and control characters; invalid UTF-8 replaced by U+FFFD).
// It writes text and reads none: readers parse with nlohmann_json inside the parts.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace catf::json {

// A JSON string literal of `s`, appended or returned.
void append_string(std::string& out, std::string_view s);
std::string quoted(std::string_view s);
// A double's shortest round-trip text, or null when it is not finite.
void append_number(std::string& out, double v);
std::string number(double v);

// A JSON text built value by value: objects take key() then a value, arrays take values. Misuse
// (a value without a key in an object, a key in an array, closing what is not open) throws
// catf::Error, a programming mistake found by the first test that writes it.
class Writer {
 public:
  Writer& begin_object();
  Writer& end_object();
  Writer& begin_array();
  Writer& end_array();
  Writer& key(std::string_view name);

  Writer& value(double v);
  Writer& value(bool v);
  Writer& value(std::string_view s);
  Writer& value(const std::string& s) { return value(std::string_view(s)); }
  Writer& value(const char* s) { return value(std::string_view(s)); }
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  Writer& value(T v) {
    return std::is_signed_v<T> ? integer(static_cast<long long>(v)) : unsigned_integer(static_cast<unsigned long long>(v));
  }
  Writer& null();
  // A figure rounded to `decimals` places ("%.3f": measured times, a report's rounded figures);
  // null when not finite.
  Writer& fixed(double v, int decimals);
  // A whole JSON value written elsewhere (a model file's stored information), inserted as it is.
  Writer& raw(std::string_view json);
  // A line break before the next key, value or closing bracket (after a comma), for files
  // people read a line at a time.
  Writer& line_break();

  // key(name) then the value.
  template <class T>
  Writer& field(std::string_view name, const T& v) {
    return key(name).value(v);
  }
  Writer& field_fixed(std::string_view name, double v, int decimals) { return key(name).fixed(v, decimals); }
  // An array of numbers.
  template <class T>
  Writer& array(std::string_view name, const std::vector<T>& values) {
    key(name).begin_array();
    for (const T& v : values) value(v);
    return end_array();
  }

  // The text so far; complete() once every object and array is closed.
  const std::string& text() const { return out_; }
  bool complete() const;
  // The finished text (throws catf::Error unless complete()).
  std::string take();

 private:
  Writer& integer(long long v);
  Writer& unsigned_integer(unsigned long long v);
  void before_value();
  void close(char kind);
  void flush_break();

  std::string out_;
  std::vector<char> open_;  // 'o' or 'a', innermost last
  bool first_ = true;       // no value yet in the innermost container
  bool keyed_ = false;      // a key written, its value awaited
  bool values_ = false;     // a top-level value written
  bool break_ = false;      // line_break() asked for, written before what comes next
};

}  // namespace catf::json
