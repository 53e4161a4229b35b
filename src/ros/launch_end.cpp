#include "coop_mapping/ros/launch_end.h"

#include <ros/ros.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace coop_mapping {

namespace {

// argv of a process from /proc/<pid>/cmdline (NUL-separated); empty when unreadable.
std::vector<std::string> commandLine(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::string> argv;
  std::string cur;
  for (char c : raw) {
    if (c == '\0') {
      argv.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) argv.push_back(cur);
  return argv;
}

std::string baseName(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

bool requestLaunchShutdown(double grace_s, std::string* why) {
  const pid_t parent = getppid();
  // roslaunch is a Python script: "python3 /usr/bin/roslaunch ..." or "roslaunch ..." itself.
  bool is_roslaunch = false;
  const std::vector<std::string> argv = commandLine(parent);
  for (size_t i = 0; i < argv.size() && i < 2; ++i)
    if (baseName(argv[i]) == "roslaunch") is_roslaunch = true;
  if (!is_roslaunch) {
    if (why)
      *why = "parent process " + std::to_string(parent) + " (" +
             (argv.empty() ? std::string("?") : baseName(argv.size() > 1 ? argv[1] : argv[0])) +
             ") is not roslaunch";
    return false;
  }
  if (kill(parent, SIGINT) != 0) {
    if (why) *why = std::string("SIGINT to roslaunch failed: ") + std::strerror(errno);
    return false;
  }
  std::thread([grace_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(grace_s));
    ros::requestShutdown();
  }).detach();
  return true;
}

}  // namespace coop_mapping
