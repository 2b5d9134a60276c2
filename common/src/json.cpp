#include "catf/common/json.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "catf/common/csv.h"
#include "catf/common/error.h"

namespace catf::json {

void append_string(std::string& out, std::string_view s) {
  bool plain = true;  // printable ASCII without a quote or a backslash is its own escape
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    plain = plain && u >= 0x20 && u < 0x80 && c != '"' && c != '\\';
  }
  if (plain) {
    out += '"';
    out.append(s.data(), s.size());
    out += '"';
    return;
  }
  // nlohmann_json's escaping: \" \\ \b \f \n \r \t, other control characters as \u00XX, UTF-8
  // kept, an invalid byte sequence replaced by U+FFFD.
  out += nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string quoted(std::string_view s) {
  std::string out;
  append_string(out, s);
  return out;
}

void append_number(std::string& out, double v) {
  if (std::isfinite(v))
    csv::append_number(out, v);
  else
    out += "null";
}

std::string number(double v) {
  std::string out;
  append_number(out, v);
  return out;
}

bool Writer::complete() const { return open_.empty() && values_ && !keyed_; }

std::string Writer::take() {
  if (!complete()) throw Error("json::Writer: the text is not complete (an object or array is open)");
  flush_break();
  values_ = false;
  return std::move(out_);
}

void Writer::before_value() {
  if (open_.empty()) {
    if (values_) throw Error("json::Writer: a second value at the top level");
    values_ = true;
    flush_break();
    return;
  }
  if (open_.back() == 'o') {
    if (!keyed_) throw Error("json::Writer: a value in an object without its key");
    keyed_ = false;
    return;
  }
  if (!first_) out_ += ',';
  first_ = false;
  flush_break();
}

Writer& Writer::key(std::string_view name) {
  if (open_.empty() || open_.back() != 'o' || keyed_) throw Error("json::Writer: a key outside an object, or two keys");
  if (!first_) out_ += ',';
  first_ = false;
  flush_break();
  append_string(out_, name);
  out_ += ':';
  keyed_ = true;
  return *this;
}

Writer& Writer::begin_object() {
  before_value();
  out_ += '{';
  open_.push_back('o');
  first_ = true;
  return *this;
}

Writer& Writer::begin_array() {
  before_value();
  out_ += '[';
  open_.push_back('a');
  first_ = true;
  return *this;
}

void Writer::close(char kind) {
  if (open_.empty() || open_.back() != kind || keyed_)
    throw Error(std::string("json::Writer: closing an ") + (kind == 'o' ? "object" : "array") + " that is not open");
  open_.pop_back();
  flush_break();
  out_ += kind == 'o' ? '}' : ']';
  first_ = false;
}

Writer& Writer::end_object() {
  close('o');
  return *this;
}

Writer& Writer::end_array() {
  close('a');
  return *this;
}

Writer& Writer::value(double v) {
  before_value();
  append_number(out_, v);
  return *this;
}

Writer& Writer::value(bool v) {
  before_value();
  out_ += v ? "true" : "false";
  return *this;
}

Writer& Writer::value(std::string_view s) {
  before_value();
  append_string(out_, s);
  return *this;
}

Writer& Writer::integer(long long v) {
  before_value();
  out_ += std::to_string(v);
  return *this;
}

Writer& Writer::unsigned_integer(unsigned long long v) {
  before_value();
  out_ += std::to_string(v);
  return *this;
}

Writer& Writer::null() {
  before_value();
  out_ += "null";
  return *this;
}

Writer& Writer::fixed(double v, int decimals) {
  if (!std::isfinite(v)) return null();
  before_value();
  char buf[352];  // DBL_MAX in %f is 309 digits
  std::snprintf(buf, sizeof buf, "%.*f", decimals < 0 ? 0 : decimals > 17 ? 17 : decimals, v);
  out_ += buf;
  return *this;
}

Writer& Writer::raw(std::string_view json) {
  before_value();
  out_.append(json.data(), json.size());
  return *this;
}

Writer& Writer::line_break() {
  break_ = true;
  return *this;
}

void Writer::flush_break() {
  if (break_) out_ += '\n';
  break_ = false;
}

}  // namespace catf::json
