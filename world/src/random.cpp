#include "shoal/world/random.hpp"

#include <cmath>

namespace shoal::world {

double CounterRng::Gaussian(std::int64_t utime, std::uint64_t index) const {
  const double u1 = Uniform(utime, 2 * index);
  const double u2 = Uniform(utime, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace shoal::world
