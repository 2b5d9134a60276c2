// The one exception type of catf::predictor: bad configurations, unreadable or corrupted model
// files, inputs that do not fit a model. The message names the file or the field.
#pragma once

#include <string>

#include "catf/common/error.h"

namespace catf::predictor {

class PredictorError : public catf::Error {
 public:
  using catf::Error::Error;
};

}  // namespace catf::predictor
