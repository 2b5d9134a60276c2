#include "nn/sinusoid_encoding.h"

#include <cmath>

namespace catf::predictor::internal {

torch::Tensor sinusoid_encoding(std::int64_t length, std::int64_t d) {
  torch::Tensor pe = torch::zeros({length, d});
  auto a = pe.accessor<float, 2>();
  for (std::int64_t pos = 0; pos < length; ++pos)
    for (std::int64_t i = 0; i < d; i += 2) {
      const double angle = static_cast<double>(pos) / std::pow(10000.0, static_cast<double>(i) / static_cast<double>(d));
      a[pos][i] = static_cast<float>(std::sin(angle));
      if (i + 1 < d) a[pos][i + 1] = static_cast<float>(std::cos(angle));
    }
  return pe;
}

}  // namespace catf::predictor::internal
