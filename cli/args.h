// A small command-line flag parser: --flag VALUE, --flag (boolean), and --xy X Y.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "catf/common/error.h"

namespace catf::cli {

// Thrown for bad usage; main prints it as one line and exits with status 2.
class UsageError : public catf::Error {
 public:
  using catf::Error::Error;
};

// f(), with a library error turned into a UsageError: for a flag's value that the library
// parses or checks (exit 2, not 1).
template <class F>
auto as_usage_error(F f) -> decltype(f()) {
  try {
    return f();
  } catch (const UsageError&) {
    throw;
  } catch (const catf::Error& e) {
    throw UsageError(e.what());
  }
}

class Args {
 public:
  // `valued` flags take one value (`--xy` takes two); `switches` take none. Others are refused.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& valued,
       const std::set<std::string>& switches, const std::map<std::string, int>& multi = {});

  bool has(const std::string& flag) const { return values_.count(flag) > 0; }
  std::string get(const std::string& flag, const std::string& fallback = "") const;
  std::string require(const std::string& flag) const;
  const std::vector<std::string>& all(const std::string& flag) const;
  double number(const std::string& flag, double fallback) const;
  long integer(const std::string& flag, long fallback) const;

 private:
  std::map<std::string, std::vector<std::string>> values_;
};

// Parses a finite double, or throws UsageError naming `what`.
double parse_double(const std::string& text, const std::string& what);

}  // namespace catf::cli
