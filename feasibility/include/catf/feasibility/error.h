// The one exception type of catf::feasibility: its message names the file, the line and the field.
#pragma once

#include <string>

#include "catf/common/error.h"

namespace catf::feasibility {

class FeasibilityError : public catf::Error {
 public:
  using catf::Error::Error;
};

}  // namespace catf::feasibility
