#include "shoal/environment/cli.hpp"

int main(int argc, char** argv) { return shoal::environment::EnvironmentMain(argc, argv); }
