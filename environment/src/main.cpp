// shoal-environment: convert / info (pure core) and serve (the LCM node).
#include <iostream>

#include "shoal/environment/cli.hpp"
#include "shoal/environment/environment_node.hpp"

int main(int argc, char** argv) {
  using namespace shoal::environment;
  std::vector<Subcommand> subcommands = CoreSubcommands();
  subcommands.push_back(ServeSubcommand());
  return RunSubcommands(subcommands, argc, argv, std::cout, std::cerr);
}
