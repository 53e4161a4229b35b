#!/usr/bin/env bash
# Installs every Debian package the build, tests, benchmarks and demo need.
# Idempotent: when everything is present it only runs dpkg-query (well under a second).
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export DEBIAN_FRONTEND=noninteractive

PKGS=(
  # toolchain (a minbase Debian has none of it)
  build-essential cmake python3 pkg-config ca-certificates git make
  # ROS 1 from Debian (see shared/PLATFORM.md)
  catkin ros-message-generation ros-message-runtime libroscpp-dev
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-nav-msgs ros-visualization-msgs ros-tf2-msgs
  ros-rosgraph-msgs ros-std-srvs libstd-msgs-dev libstd-srvs-dev
  libgeometry-msgs-dev libsensor-msgs-dev libnav-msgs-dev libvisualization-msgs-dev
  libtf2-dev libtf2-ros-dev libtf2-geometry-msgs-dev libtf2-msgs-dev
  libopencv-dev libcv-bridge-dev libimage-transport-dev
  libpcl-dev libpcl-conversions-dev libeigen3-dev liboctomap-dev
  liburdfdom-dev liburdf-dev librosbag-dev librostest-dev
  python3-rostest python3-roslaunch python3-rosbag rosbash rosout python3-rosmaster
  python3-rostopic python3-rosnode python3-rosservice python3-rosmsg
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs
  python3-tf2-msgs python3-rosgraph-msgs python3-std-srvs python3-visualization-msgs
  ros-robot-state-publisher
  # diagnostics of the drivers and the coordinator (/diagnostics, diagnostic_updater)
  libdiagnostic-updater-dev libdiagnostic-msgs-dev ros-diagnostic-msgs python3-diagnostic-msgs
  # nodelets (src/ros/nodelets.cpp, launch manager:=...): the library, pluginlib, the manager
  libnodeletlib-dev libnodelet-dev libnodeletlib-tools python3-nodelet pluginlib-dev
  libgtest-dev googletest libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  python3-matplotlib python3-numpy python3-yaml
  catkin-lint clang-format
  # multi-host tests; roslaunch starts a <machine>'s nodes over SSH (paramiko); the
  # scenario_netns test runs its own sshd inside each robot's network namespace
  iproute2 nftables procps openssh-server python3-paramiko
  # rviz (two_masters.launch rviz:=true) and its headless render check (scenario_rviz)
  rviz xvfb xauth imagemagick libgl1-mesa-dri python3-pil
)

# roslaunch always calls the local machine "localhost"; a bare system (debootstrap minbase)
# has no /etc/hosts, so the name does not resolve and every roslaunch/rostest fails.
if ! getent hosts localhost >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "install_deps: 'localhost' does not resolve; adding it to /etc/hosts"
    printf '127.0.0.1\tlocalhost\n::1\tlocalhost ip6-localhost ip6-loopback\n' >> /etc/hosts
  else
    echo "install_deps: 'localhost' does not resolve (add '127.0.0.1 localhost' to /etc/hosts)" >&2
  fi
fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install_deps: missing packages (${missing[*]}) and not root; run as root" >&2
  exit 1
fi

echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
# openssh-server's postinst would start a system-wide sshd on port 22: the tests start their
# own, inside their network namespaces, so keep the package scripts from starting services.
policy=/usr/sbin/policy-rc.d
if [ ! -e "$policy" ]; then
  printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy"
  trap 'rm -f "$policy"' EXIT
fi
stamp=/var/lib/apt/periodic/coop_mapping_update_stamp
if [ ! -f "$stamp" ] || [ -n "$(find "$stamp" -mmin +360 2>/dev/null)" ]; then
  apt-get update -qq
  mkdir -p "$(dirname "$stamp")" && touch "$stamp"
fi
if ! apt-get install -y -qq --no-install-recommends "${missing[@]}"; then
  # The package lists may be stale: refresh once and retry.
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
