// The one CSV reader of catf, over text in memory (RFC 4180 quotes, no embedded newlines; a UTF-8
// byte order mark skipped), strict number parsing and the readers' error messages
// ("FILE: line N: field F: what", thrown as catf::Error).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "catf/common/error.h"

namespace catf::csv {

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& field, const std::string& what);
[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& what);

class CsvReader {
 public:
  // Takes the text by value: quoted fields are unescaped in place.
  CsvReader(std::string text, std::string name);

  // The next non-empty line's fields (views into the reader's text, valid until the reader dies).
  // Returns false at the end. line() is the line number (1-based) of the row just read.
  bool next(std::vector<std::string_view>& fields);
  std::size_t line() const { return line_; }
  const std::string& name() const { return name_; }

 private:
  std::string text_;
  std::string name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

// Header column lookup: the index of `name` among `header`, or npos. Names match without regard
// to ASCII case ("X" is column x), as spreadsheet exports differ in case.
std::size_t column(const std::vector<std::string_view>& header, std::string_view name);

// Parsers: the whole field must be the number. Return false on anything else.
bool parse_double(std::string_view text, double& out);
bool parse_int(std::string_view text, long long& out);
// An integer, or a number with an integral value ("12.0": pandas writes int columns with gaps so).
bool parse_integral(std::string_view text, long long& out);

// Readers' field parsers: on failure, throw naming file, line and field.
double finite_field(const CsvReader& reader, std::string_view text, const std::string& field);
long long integer_field(const CsvReader& reader, std::string_view text, const std::string& field, long long min,
                        long long max);

// Shortest text that reads back to the same double (catf's one number formatter).
void append_number(std::string& out, double v);
std::string number_text(double v);
// A CSV field, quoted if it holds a comma, a quote, a newline or leading/trailing spaces.
void append_field(std::string& out, const std::string& s);

}  // namespace catf::csv
