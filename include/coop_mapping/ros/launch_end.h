// Ending a roslaunch from one of its nodes the way a user does (Ctrl-C), so that a run that
// ended normally does not read as a crash.
#pragma once

#include <string>

namespace coop_mapping {

/// @brief Asks the roslaunch that started this process to shut the whole launch down: SIGINT
/// to the parent process when it is `roslaunch` (as Ctrl-C; its processes end without the
/// "REQUIRED process [...] has died!" banner a required node's exit gives). roslaunch's
/// SIGINT then ends this node too; should it not come within `grace_s` wall seconds, this node
/// shuts itself down. Returns false, with the reason in *why, when the parent is not roslaunch
/// (run by hand or by rostest) or the signal fails; the caller then ends as before.
bool requestLaunchShutdown(double grace_s, std::string* why);

}  // namespace coop_mapping
