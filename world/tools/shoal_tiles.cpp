// shoal-tiles: thin executable over TilesMain (same as `shoal tiles`).
#include "shoal/world/tiler.hpp"

int main(int argc, char** argv) { return shoal::world::TilesMain(argc, argv); }
