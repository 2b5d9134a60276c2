// The one exception type of the data part: its message names the file and the place (line,
// element, row, field), like catf::map::MapError.
#pragma once

#include <string>

#include "catf/common/error.h"

namespace catf::dataset {

class DataError : public catf::Error {
 public:
  using catf::Error::Error;
};

}  // namespace catf::dataset
