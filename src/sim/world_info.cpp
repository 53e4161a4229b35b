#include "coop_mapping/sim/world_info.h"

#include <cstdio>
#include <string>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

int worldInfoMain(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sim_world_info <world name or path>  (built-in: ");
    for (const auto& n : World::builtinNames()) std::fprintf(stderr, "%s ", n.c_str());
    std::fprintf(stderr, ")\n");
    return 2;
  }
  std::string err;
  const auto w = World::load(argv[1], &err);
  if (!w) {
    std::fprintf(stderr, "sim_world_info: %s\n", err.c_str());
    return 1;
  }
  std::printf("world %s (%s)\n", w->name().c_str(), w->sourcePath().c_str());
  std::printf(
      "  size %.2f x %.2f m, %d x %d cells of %.3f m, origin (%.2f, %.2f), wall height %.2f m\n",
      w->size().x(), w->size().y(), w->plan().width, w->plan().height, w->resolution(),
      w->origin().x(), w->origin().y(), w->wallHeight());
  std::printf("  free area %.1f m^2\n", w->freeCellCount() * w->resolution() * w->resolution());
  for (const std::string r : {"master1", "master2", "slave1", "slave2", "slave3", "slave4"}) {
    const auto p = w->startPose(r);
    if (p)
      std::printf("  start %-8s (%.2f, %.2f, %.2f)%s\n", r.c_str(), p->x, p->y, p->theta,
                  w->explicitStarts().count(r) ? "" : " auto");
  }
  int counts[4] = {0, 0, 0, 0};
  for (const auto& lm : w->landmarks()) {
    ++counts[static_cast<int>(lm.type)];
    const auto c = lm.centre();
    std::printf("  landmark %2d %-12s centre (%.2f, %.2f, %.2f) yaw %.2f size %.2f x %.2f\n", lm.id,
                landmarkTypeName(lm.type), c.x(), c.y(), c.z(), lm.yaw, lm.width, lm.height);
  }
  std::printf("  %d doors, %d extinguishers, %d bins, %d panels\n", counts[0], counts[1], counts[2],
              counts[3]);
  if (w->featureReport().requested) std::printf("  %s\n", w->featureReport().summary().c_str());
  return 0;
}

}  // namespace sim
}  // namespace coop_mapping
