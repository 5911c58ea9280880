#pragma once
// Campaign statistics (docs/SWEEP.md, "summary.json").
//
// Wilson score interval for a binomial proportion (Wilson 1927; Newcombe,
// Stat. Med. 17:857, 1998, method 3): with p = k/n and z the normal quantile,
//   centre = (p + z^2/2n) / (1 + z^2/n)
//   half   = z / (1 + z^2/n) * sqrt(p(1-p)/n + z^2/4n^2)
// It stays inside [0, 1] and is sound for k = 0 or k = n, unlike p +- z se.
//
// Quantiles by linear interpolation between order statistics (Hyndman &
// Fan 1996 type 7, numpy's and R's default): q(p) = x[h] + (h - floor h)
// (x[h+1] - x[h]) with h = (n - 1) p on the sorted sample.
#include <utility>
#include <vector>

namespace shoal::sweep {

inline constexpr double kZ95 = 1.959963984540054;  // two-sided 95 %: Phi^-1(0.975)

// [lo, hi] of the Wilson interval; n = 0 gives [0, 1].
std::pair<double, double> WilsonInterval(long k, long n, double z = kZ95);

// q in [0, 1]; `values` need not be sorted; empty gives NaN.
double Quantile(std::vector<double> values, double q);

}  // namespace shoal::sweep
