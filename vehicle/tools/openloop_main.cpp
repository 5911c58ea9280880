// shoal-openloop: see shoal/vehicle/openloop.hpp.
#include "shoal/vehicle/openloop.hpp"

int main(int argc, char** argv) { return shoal::vehicle::OpenLoopMain(argc, argv); }
