// Command line check of a world file (issue 3): `sim_world_info <world>` prints size,
// resolution, free area, start poses and landmarks; on a bad world it prints the loader's
// error (file and field) on stderr and exits 1.
#pragma once

namespace coop_mapping {
namespace sim {
/// @brief main() of sim_world_info.
int worldInfoMain(int argc, char** argv);
}  // namespace sim
}  // namespace coop_mapping
