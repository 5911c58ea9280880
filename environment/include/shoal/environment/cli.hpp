#pragma once
// The shoal-environment command line: a subcommand dispatcher. The node adds
// `serve` by passing its own Subcommand to RunSubcommands next to
// CoreSubcommands(); main() only calls EnvironmentMain.
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace shoal::environment {

struct Subcommand {
  std::string name;     // e.g. "convert"
  std::string usage;    // e.g. "convert IN OUT"
  std::string summary;  // one line for --help
  // args: the arguments after the subcommand name. Returns the exit code.
  std::function<int(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)> run;
  std::string help;     // full text for `SUBCOMMAND --help` ("" = usage and summary)
};

// convert IN OUT; info FILE. (serve: environment_node.hpp, ServeSubcommand.)
std::vector<Subcommand> CoreSubcommands();

// Dispatches argv[1] to a subcommand; --help/-h/help print usage (exit 0);
// no or an unknown subcommand prints usage to err (exit 2).
int RunSubcommands(const std::vector<Subcommand>& subcommands, int argc, char** argv, std::ostream& out,
                   std::ostream& err);

// RunSubcommands(CoreSubcommands(), argc, argv, std::cout, std::cerr).
int EnvironmentMain(int argc, char** argv);

}  // namespace shoal::environment
