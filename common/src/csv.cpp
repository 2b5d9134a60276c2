#include "catf/common/csv.h"

#include <charconv>
#include <cmath>
#include <cctype>

namespace catf::csv {

void fail(const std::string& file, std::size_t line, const std::string& field, const std::string& what) {
  throw Error(file + ": line " + std::to_string(line) + ": field " + field + ": " + what);
}

void fail(const std::string& file, std::size_t line, const std::string& what) {
  throw Error(file + ": line " + std::to_string(line) + ": " + what);
}

CsvReader::CsvReader(std::string text, std::string name) : text_(std::move(text)), name_(std::move(name)) {
  // A UTF-8 byte order mark is not part of the first column's name.
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool CsvReader::next(std::vector<std::string_view>& fields) {
  while (pos_ < text_.size()) {
    ++line_;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    const std::size_t begin = pos_;
    pos_ = end + 1;
    std::size_t stop = end;
    if (stop > begin && text_[stop - 1] == '\r') --stop;
    if (trim(std::string_view(text_.data() + begin, stop - begin)).empty()) continue;
    fields.clear();
    std::size_t i = begin;
    while (true) {
      // Skip leading blanks of a field.
      while (i < stop && (text_[i] == ' ' || text_[i] == '\t')) ++i;
      if (i < stop && text_[i] == '"') {
        // Quoted: unescape "" in place, then expect a comma or the end of the line.
        std::size_t out = i + 1, in = i + 1;
        bool closed = false;
        while (in < stop) {
          if (text_[in] == '"') {
            if (in + 1 < stop && text_[in + 1] == '"') {
              text_[out++] = '"';
              in += 2;
              continue;
            }
            closed = true;
            ++in;
            break;
          }
          text_[out++] = text_[in++];
        }
        if (!closed) fail(name_, line_, "unterminated quoted field (a field may not span lines)");
        fields.emplace_back(text_.data() + i + 1, out - (i + 1));
        while (in < stop && (text_[in] == ' ' || text_[in] == '\t')) ++in;
        if (in < stop && text_[in] != ',') fail(name_, line_, "text after a closing quote");
        if (in >= stop) break;
        i = in + 1;
        if (i == stop) {
          fields.emplace_back();
          break;
        }
        continue;
      }
      std::size_t comma = text_.find(',', i);
      if (comma == std::string::npos || comma > stop) comma = stop;
      fields.push_back(trim(std::string_view(text_.data() + i, comma - i)));
      if (comma >= stop) break;
      i = comma + 1;
      if (i == stop) {
        fields.emplace_back();
        break;
      }
    }
    return true;
  }
  return false;
}

std::size_t column(const std::vector<std::string_view>& header, std::string_view name) {
  const auto same = [](std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
    return true;
  };
  for (std::size_t k = 0; k < header.size(); ++k)
    if (same(header[k], name)) return k;
  return std::string::npos;
}

bool parse_double(std::string_view text, double& out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  if (*first == '+') ++first;  // from_chars does not take a leading '+'
  if (first == last) return false;
  const auto [ptr, ec] = std::from_chars(first, last, out, std::chars_format::general);
  return ec == std::errc() && ptr == last;
}

bool parse_int(std::string_view text, long long& out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  if (*first == '+') ++first;
  if (first == last) return false;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

bool parse_integral(std::string_view text, long long& out) {
  if (parse_int(text, out)) return true;
  double d = 0.0;
  if (!parse_double(text, d) || !std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9e15) return false;
  out = static_cast<long long>(d);
  return true;
}

double finite_field(const CsvReader& reader, std::string_view text, const std::string& field) {
  double v = 0.0;
  if (!parse_double(text, v)) fail(reader.name(), reader.line(), field, "'" + std::string(text) + "' is not a number");
  if (!std::isfinite(v)) fail(reader.name(), reader.line(), field, "'" + std::string(text) + "' is not finite");
  return v;
}

long long integer_field(const CsvReader& reader, std::string_view text, const std::string& field, long long min,
                        long long max) {
  long long v = 0;
  if (!parse_integral(text, v)) fail(reader.name(), reader.line(), field, "'" + std::string(text) + "' is not an integer");
  if (v < min || v > max)
    fail(reader.name(), reader.line(), field,
         std::to_string(v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

void append_number(std::string& out, double v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? ptr : buf);
}

std::string number_text(double v) {
  std::string out;
  append_number(out, v);
  return out;
}

void append_field(std::string& out, const std::string& s) {
  const bool quote = s.find_first_of(",\"\n\r") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' ' || s.front() == '\t' || s.back() == '\t'));
  if (!quote) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

}  // namespace catf::csv
