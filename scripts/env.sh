# Sourced by every script that builds or runs ROS (bash). Sets a sane PATH (the pyenv
# python3 pitfall of PLATFORM.md), keeps ROS's files under build/, and sources the devel
# space when it exists.
COOP_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export COOP_ROOT
export COOP_BUILD="${COOP_BUILD:-$COOP_ROOT/build}"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_HOME="$COOP_BUILD/ros_home"
export ROS_LOG_DIR="$COOP_BUILD/ros_home/log"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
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
