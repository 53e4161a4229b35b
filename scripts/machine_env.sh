#!/usr/bin/env bash
# env-loader of the <machine> tags in launch/two_masters.launch (machines:=true): roslaunch
# runs "machine_env.sh roslaunch -c ..." on each robot's host over SSH, in a bare login
# environment. Sources ROS and this package's devel space (scripts/env.sh), and makes the
# host reachable by the others: ROS_IP is the host's own address unless already set
# (COOP_ROS_IP overrides it; a host with several interfaces should set it).
#   COOP_BUILD   build dir of the package on this host (default: <repo>/build)
set -e
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ -n "${COOP_ROS_IP:-}" ]; then
  export ROS_IP="$COOP_ROS_IP"
elif [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  ROS_IP="$(ip -4 -o addr show scope global 2>/dev/null | awk '{print $4}' | cut -d/ -f1 | head -n1)"
  export ROS_IP="${ROS_IP:-127.0.0.1}"
fi
# env.sh names this host by ROS_HOSTNAME (default localhost): use the address instead, or the
# other hosts would connect to their own loopback.
if [ -n "${ROS_IP:-}" ]; then
  export ROS_HOSTNAME="$ROS_IP"
fi
# shellcheck disable=SC1091
source "$here/env.sh"
exec "$@"
