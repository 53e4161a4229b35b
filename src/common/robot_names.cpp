#include "coop_mapping/common/robot_names.h"

namespace coop_mapping {

std::string robotNameFromNamespace(const std::string& ns) {
  size_t end = ns.size();
  while (end > 0 && ns[end - 1] == '/') --end;
  const size_t slash = ns.find_last_of('/', end == 0 ? 0 : end - 1);
  const size_t begin = (slash == std::string::npos || slash >= end) ? 0 : slash + 1;
  return ns.substr(begin, end - begin);
}

std::string prefixedFrame(const std::string& robot, const std::string& frame) {
  return robot.empty() ? frame : robot + "/" + frame;
}

}  // namespace coop_mapping
