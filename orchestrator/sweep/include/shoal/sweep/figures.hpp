#pragma once
// A campaign's figures through shoal_plot (orchestrator/plot):
//   success_vs_<parameter>.png  success rate against each varied parameter,
//                               with Wilson 95 % error bars (one line per
//                               value of the other parameter when there are
//                               two; pooled over the others otherwise);
//   metrics.png                 the distribution of every metric (histograms).
#include <string>
#include <vector>

#include "shoal/sweep/results.hpp"

namespace shoal::sweep {

// Writes the PNGs into dir; returns their file names.
std::vector<std::string> WriteCampaignFigures(const Plan& p, const std::vector<RunRecord>& runs, const std::string& dir);

}  // namespace shoal::sweep
