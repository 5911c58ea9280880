#pragma once
#include <string>
#include <vector>

namespace shoal::launcher {

struct RegressRow {
  std::string scenario;
  int exit_code{-1};
  double sim_s{0}, wall_s{0}, rtf{0};
  std::vector<std::string> failed;
};

// `shoal regress`: scenarios as regression tests, in parallel up to the core count.
int RegressMain(int argc, char** argv, const std::string& bin_dir, const std::string& default_dir);

}  // namespace shoal::launcher
