// sim_world_info <world name or path>: loads a world, prints a summary, exits 1 on error.
#include "coop_mapping/sim/world_info.h"

int main(int argc, char** argv) { return coop_mapping::sim::worldInfoMain(argc, argv); }
