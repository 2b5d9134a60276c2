// The root of every exception catf throws on bad input or a failed operation. Each part derives
// its own type from it (MapError, FeasibilityError, DataError, PredictorError), so a caller can
// catch one part's errors, or every catf error with one handler. Messages name the file and the
// place ("FILE: line 12: field x: not a number").
#pragma once

#include <stdexcept>
#include <string>

namespace catf {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace catf
