# Sourced by every script that builds or runs ROS (bash). Sets a sane PATH (the pyenv
# python3 pitfall of PLATFORM.md), keeps ROS's files under build/, and sources the devel
# space when it exists.
COOP_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export COOP_ROOT
export COOP_BUILD="${COOP_BUILD:-$COOP_ROOT/build}"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_HOME="$COOP_BUILD/ros_home"
export ROS_LOG_DIR="$COOP_BUILD/ros_home/log"
# A bare system (debootstrap minbase, some containers) may have no /etc/hosts entry for
# "localhost": fall back to the loopback address so roslaunch can tell it is local.
if getent hosts localhost >/dev/null 2>&1; then
  coop_host=localhost
else
  coop_host=127.0.0.1
fi
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://$coop_host:11311}"
export ROS_HOSTNAME="${ROS_HOSTNAME:-$coop_host}"
export PYTHONDONTWRITEBYTECODE=1
mkdir -p "$ROS_LOG_DIR"
if [ -f "$COOP_BUILD/devel/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$COOP_BUILD/devel/setup.bash"
  # The package's source tree is where roslaunch/rostest find launch and config files.
  case ":${ROS_PACKAGE_PATH:-}:" in
    *":$COOP_ROOT:"*) ;;
    *) export ROS_PACKAGE_PATH="$COOP_ROOT${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}" ;;
  esac
fi
