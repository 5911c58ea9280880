#include <gtest/gtest.h>

#include <cmath>

#include "shoal/world/random.hpp"

namespace shoal::world {
namespace {

TEST(CounterRng, SameKeySameDrawRegardlessOfOrder) {
  const CounterRng a(42, "tethys", "ahrs");
  const double late = a.Gaussian(2'000'000, 3);
  const double early = a.Gaussian(1'000'000, 0);
  const CounterRng b(42, "tethys", "ahrs");
  EXPECT_EQ(b.Gaussian(1'000'000, 0), early);
  EXPECT_EQ(b.Gaussian(2'000'000, 3), late);
}

TEST(CounterRng, DifferentStreamsDiffer) {
  const CounterRng a(42, "tethys", "ahrs");
  const CounterRng b(42, "tethys", "dvl");
  const CounterRng c(43, "tethys", "ahrs");
  EXPECT_NE(a.Bits(0), b.Bits(0));
  EXPECT_NE(a.Bits(0), c.Bits(0));
}

TEST(CounterRng, GaussianMomentsMatch) {
  // 200k draws: the standard error of the mean is 1/sqrt(2e5) = 0.0022 and of
  // the variance ~ sqrt(2/2e5) = 0.0032; 5 sigma bounds.
  const CounterRng r(7, "n", "s");
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double g = r.Gaussian(i, 0);
    sum += g;
    sum2 += g * g;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.011);
  EXPECT_NEAR(sum2 / n - mean * mean, 1.0, 0.016);
}

}  // namespace
}  // namespace shoal::world
