#pragma once
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "shoal/launcher/run.hpp"

namespace shoal::launcher {

// Subcommands contributed by components: (name, main(argc, argv)) where
// argv[0] is the subcommand itself.
using CommandMain = std::function<int(int, char**)>;
std::vector<std::pair<std::string, CommandMain>>& ExtraCommands();

// The human-readable end of `shoal run`.
void PrintRunReport(std::ostream& out, const RunResult& r);

}  // namespace shoal::launcher
