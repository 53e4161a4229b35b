#!/usr/bin/env bash
# Multi-machine scenario (issue 10): the small end-to-end run (lab_20x20, 2 masters x 1 slave,
# perception off) with every robot on a host of its own, in network namespaces made here:
#   h2 10.232.N.2  master1 + ROS master, sim clock, team1's responder, map fusion, monitor
#   h3 10.232.N.3  master2 + team2's responder      h4 .4 slave1      h5 .5 slave2
# One `roslaunch two_masters.launch machines:=true` on h2 starts the other hosts' nodes through
# the <machine> tags, over SSH to an sshd this test runs inside each host (own host and client
# keys in a temp dir; env-loader scripts/machine_env.sh). Checks: each robot's nodes run on its
# host; the run ends with coverage >= 0.95, every slave's scans fused across hosts, nothing lost,
# model error <= 5 cm. Writes a JUnit file ($1). Needs root, ip, sshd, paramiko (scripts/install_deps.sh).
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
XML="${1:-${COOP_BUILD:-$ROOT/build}/test_results/coop_mapping/scenario_netns.xml}"
# shellcheck source=netns_lib.sh
source "$ROOT/test/integration/netns_lib.sh"
netns_init scenario_netns "$XML"
WORK=$(mktemp -d /tmp/scenario_netns.XXXXXX)
abort() { check "${1}" "${2}"; netns_cleanup; trap - EXIT; report; echo "scenario_netns: logs kept in $WORK" >&2; exit 1; }
trap 'netns_cleanup' EXIT
trap 'abort interrupted "killed by a signal"' INT TERM
WALL_LIMIT=${SCENARIO_NETNS_WALL:-420}

ID=$(( $$ % 200 + 20 ))
TAG="sc${ID}"
NET="10.232.$ID"
[ "$(id -u)" = 0 ] || abort setup "needs root for ip netns (running as uid $(id -u))"
for c in ip ssh-keygen /usr/sbin/sshd; do
  command -v "$c" >/dev/null || abort setup "$c not installed (run scripts/install_deps.sh)"
done
/usr/bin/python3 -c 'import paramiko' 2>/dev/null || abort setup "python3-paramiko not installed (roslaunch needs it for <machine>)"
: "${COOP_BUILD:=$ROOT/build}"
BIN="$COOP_BUILD/devel/lib/coop_mapping"
for b in master_explorer slave_agent map_fusion scenario_monitor coordinator sim_clock odete_sim rosi_sim rosi_capture; do
  [ -x "$BIN/$b" ] || abort setup "$b not built in $BIN"
done

netns_add_hosts "$TAG" "$NET" 4 || abort setup "ip netns / veth setup failed"
H_M1="${TAG}h2"; H_M2="${TAG}h3"; H_S1="${TAG}h4"; H_S2="${TAG}h5"

# --- SSH: a host key for every sshd, one client key, known_hosts for the client ----------
SSH="$WORK/ssh"; CLIENT_HOME="$WORK/home"
mkdir -p "$SSH" "$CLIENT_HOME/.ssh" /run/sshd
chmod 700 "$CLIENT_HOME/.ssh"
ssh-keygen -q -t ed25519 -N "" -f "$SSH/host_key" || abort setup "ssh-keygen (host key)"
ssh-keygen -q -t ed25519 -N "" -f "$CLIENT_HOME/.ssh/id_ed25519" || abort setup "ssh-keygen (client key)"
cp "$CLIENT_HOME/.ssh/id_ed25519.pub" "$SSH/authorized_keys"
: >"$CLIENT_HOME/.ssh/known_hosts"
for i in 3 4 5; do
  echo "$NET.$i $(cut -d' ' -f1,2 "$SSH/host_key.pub")" >>"$CLIENT_HOME/.ssh/known_hosts"
done
for i in 3 4 5; do
  ns="${TAG}h$i"
  ip netns exec "$ns" /usr/sbin/sshd -D -e -f /dev/null -o ListenAddress="$NET.$i" \
    -o HostKey="$SSH/host_key" -o AuthorizedKeysFile="$SSH/authorized_keys" \
    -o PermitRootLogin=prohibit-password -o PasswordAuthentication=no -o UsePAM=no \
    -o StrictModes=no -o PidFile="$SSH/sshd_$i.pid" -o MaxStartups=50 \
    >"$WORK/sshd_$i.log" 2>&1 &
  NETNS_PIDS+=($!)
  disown $!
done
for i in 3 4 5; do
  wait_for 10 "ip netns exec $H_M1 timeout 1 bash -c '</dev/tcp/$NET.$i/22' 2>/dev/null" ||
    abort setup "sshd on $NET.$i not reachable from master1's host (see $WORK/sshd_$i.log)"
done
# The remote roslaunch children: this build's devel space, their host's own address.
cat >"$WORK/env_loader.sh" <<LOADER
#!/usr/bin/env bash
export COOP_BUILD="$COOP_BUILD"
exec "$ROOT/scripts/machine_env.sh" "\$@"
LOADER
chmod +x "$WORK/env_loader.sh"

# --- the run ------------------------------------------------------------------------------
OUT="$WORK/out"
START=$(date +%s)
ip netns exec "$H_M1" env -u ROS_IP HOME="$CLIENT_HOME" ROS_HOSTNAME="$NET.2" \
  ROS_MASTER_URI="http://$NET.2:11311" COOP_BUILD="$COOP_BUILD" PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH" \
  bash -c "source '$ROOT/scripts/env.sh'; export ROS_HOME='$WORK/ros_home' ROS_LOG_DIR='$WORK/ros_home/log'; exec roslaunch coop_mapping two_masters.launch \
    machines:=true master1_host:=$NET.2 master2_host:=$NET.3 slave1_host:=$NET.4 slave2_host:=$NET.5 \
    env_loader:=$WORK/env_loader.sh world:=lab_20x20 slaves_per_master:=1 perception:=false \
    real_time_factor:=5.0 timeout:=900 out_dir:=$OUT" >"$WORK/roslaunch.log" 2>&1 &
LAUNCH=$!
NETNS_PIDS+=($LAUNCH)

# Each robot's nodes must run on its own host: roslaunch names every node's log
# <ns>-<node>-N.log, so a host's processes tell whose they are.
host_runs() {  # host_runs <netns> <robot>: true when a node of <robot> runs on that host
  local p
  for p in $(ip netns pids "$1" 2>/dev/null); do
    { tr '\0' ' ' <"/proc/$p/cmdline"; } 2>/dev/null | grep -q "__log:=[^ ]*/$2-" && return 0
  done
  return 1
}
placed=""
wait_for 180 "host_runs $H_M2 master2 && host_runs $H_S1 slave1 && host_runs $H_S2 slave2 && host_runs $H_M1 master1" || true
for pair in "$H_M1:master1" "$H_M2:master2" "$H_S1:slave1" "$H_S2:slave2"; do
  host_runs "${pair%%:*}" "${pair#*:}" || placed+="${pair#*:} not on ${pair%%:*}; "
done
for pair in "$H_M1:slave1" "$H_S1:master1" "$H_S2:master2"; do
  host_runs "${pair%%:*}" "${pair#*:}" && placed+="${pair#*:} runs on ${pair%%:*}; "
done
check robots_on_their_hosts "$placed"

# roslaunch exits when the (required) monitor has written the outputs.
while kill -0 "$LAUNCH" 2>/dev/null && [ $(( $(date +%s) - START )) -lt "$WALL_LIMIT" ]; do sleep 2; done
if kill -0 "$LAUNCH" 2>/dev/null; then
  check run_ends "roslaunch still running after $WALL_LIMIT s wall (see $WORK/roslaunch.log)"
else
  check run_ends ""
fi
echo "scenario_netns: run took $(( $(date +%s) - START )) s wall"
msg=$(/usr/bin/python3 - "$OUT/summary.json" <<'PY'
import json, sys
try:
    s = json.load(open(sys.argv[1]))
except Exception as e:
    print("no summary.json: %s" % e); sys.exit(0)
bad = []
if s.get("coverage_ratio", 0) < 0.95: bad.append("coverage %.3f < 0.95" % s.get("coverage_ratio", 0))
# Every task: each slave's scans crossed from its host to the fusion on master1's host. (It
# checked only one task while an odete_sim robot-robot collision could lock master2 and its
# slave, tasks 1/2; fixed in session 4, and a fresh-clone run of session 5 did 2/2.)
if not s.get("completed"): bad.append("run incomplete: %s" % s.get("reason"))
if s.get("tasks_done", 0) < 1 or s.get("tasks_done") != s.get("tasks_total"):
    bad.append("tasks %s/%s" % (s.get("tasks_done"), s.get("tasks_total")))
if s.get("protocol", {}).get("lost", 1) != 0: bad.append("lost %s" % s.get("protocol", {}).get("lost"))
if s.get("model_error_mean_m", 1) > 0.05: bad.append("model error %.3f m" % s.get("model_error_mean_m", 1))
print("; ".join(bad))
sys.stderr.write("summary: coverage %.3f tasks %s/%s lost %s model error %.3f m factor %.1f\n" % (
    s.get("coverage_ratio", 0), s.get("tasks_done"), s.get("tasks_total"),
    s.get("protocol", {}).get("lost"), s.get("model_error_mean_m", -1),
    s.get("sim_time_total_s", 0) / max(1e-9, s.get("wall_time_s", 1))))
PY
)
check run_maps_across_hosts "$msg"

netns_cleanup
trap - EXIT
if report; then
  rm -rf "$WORK"
else
  echo "scenario_netns: logs kept in $WORK" >&2
  exit 1
fi
