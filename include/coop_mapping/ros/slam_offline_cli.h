// Command line of the `ekf_offline` tool (kept out of main() so that main stays tiny).
#pragma once

namespace coop_mapping {
namespace slam_ros {

/// @brief Parses the arguments, runs the offline filter (or writes a simulated bag); returns
/// the process exit code (0 success, 1 error with a one-line reason on stderr, 2 usage).
int runOfflineCli(int argc, char** argv);

}  // namespace slam_ros
}  // namespace coop_mapping
