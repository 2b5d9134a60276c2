// The one exception type of the map core: its message names the file and the place.
#pragma once

#include <string>

#include "catf/common/error.h"

namespace catf::map {

class MapError : public catf::Error {
 public:
  using catf::Error::Error;
};

}  // namespace catf::map
