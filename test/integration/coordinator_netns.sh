#!/usr/bin/env bash
# Multi-host test of the coordinator (issue 4): robots as separate hosts in network namespaces
# created here (ip netns + veth + a bridge in its own namespace), one ROS master.
#   host h2 (10.231.N.2): roscore, coordinator /team1, master1 (sends 300 positions to slave1)
#   host h3 (10.231.N.3): slave1
# 1. slave1 is cut off with nftables for 10 s while master1 sends: it is declared down, then up,
#    and receives every position exactly once, in order; nothing is reported failed.
# 2. slave1 is cut off for good: declared down within down_timeout (+ one VERIFY period).
# Writes a JUnit file ($1, default build dir). Needs root and ip/nft: fails loudly otherwise.
# Everything it creates (namespaces, processes) is removed on exit, also on failure.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
XML="${1:-${COOP_BUILD:-$ROOT/build}/test_results/coop_mapping/coordinator_netns.xml}"
# shellcheck source=netns_lib.sh
source "$ROOT/test/integration/netns_lib.sh"
netns_init coordinator_netns "$XML"
abort() { check "${1}" "${2}"; netns_cleanup; trap - EXIT; report; echo "coordinator_netns: logs kept in $WORK" >&2; exit 1; }

ID=$(( $$ % 200 + 20 ))
TAG="cm${ID}"
NS_M="${TAG}h2"; NS_S="${TAG}h3"  # master1's host, slave1's host
NET="10.231.$ID"
WORK=$(mktemp -d /tmp/coordinator_netns.XXXXXX)
trap 'netns_cleanup' EXIT
trap 'abort interrupted "killed by a signal"' INT TERM

[ "$(id -u)" = 0 ] || abort setup "needs root for ip netns (running as uid $(id -u))"
command -v ip >/dev/null && command -v nft >/dev/null || abort setup "ip or nft not installed"
: "${COOP_BUILD:=$ROOT/build}"
BIN="$COOP_BUILD/devel/lib/coop_mapping"
[ -x "$BIN/coordinator" ] && [ -x "$BIN/coordinator_echo" ] || abort setup "coordinator/coordinator_echo not built in $BIN"
[ -f "$COOP_BUILD/devel/setup.bash" ] || abort setup "no devel space in $COOP_BUILD"

# --- network: bridge in its own namespace, one veth per host ------------------------------
netns_add_hosts "$TAG" "$NET" 2 || abort setup "ip netns / veth setup failed"

# --- processes ---------------------------------------------------------------------------
MASTER_URI="http://$NET.2:11311"
run_on() {  # run_on <ns> <ip> <log> <cmd...>
  local ns=$1 addr=$2 log=$3; shift 3
  ip netns exec "$ns" env -u ROS_HOSTNAME ROS_IP="$addr" ROS_MASTER_URI="$MASTER_URI" \
    ROS_HOME="$WORK/ros_$ns" ROS_LOG_DIR="$WORK/log_$ns" PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH" \
    bash -c "source '$COOP_BUILD/devel/setup.bash'; exec \"\$@\"" _ "$@" >"$log" 2>&1 &
  NETNS_PIDS+=($!)
  disown $!
}
run_on "$NS_M" "$NET.2" "$WORK/roscore.log" roscore -p 11311
for _ in $(seq 100); do
  ip netns exec "$NS_S" timeout 1 bash -c "</dev/tcp/$NET.2/11311" 2>/dev/null && break
  sleep 0.1
done
ip netns exec "$NS_S" timeout 1 bash -c "</dev/tcp/$NET.2/11311" 2>/dev/null || abort setup "ROS master not reachable from slave1's host"
DOWN_TIMEOUT=2.0; VERIFY=0.25
run_on "$NS_M" "$NET.2" "$WORK/coordinator.log" "$BIN/coordinator" __ns:=/team1 __name:=coordinator \
  "_robots:=[master1, slave1]" _down_timeout:=$DOWN_TIMEOUT _verify_period:=$VERIFY _message_ttl:=30.0
run_on "$NS_S" "$NET.3" "$WORK/slave1.out" "$BIN/coordinator_echo" __ns:=/slave1 __name:=slave1 \
  _robot:=slave1 _coordinator_ns:=/team1 _log_file:="$WORK/slave1.log"
run_on "$NS_M" "$NET.2" "$WORK/master1.out" "$BIN/coordinator_echo" __ns:=/master1 __name:=master1 \
  _robot:=master1 _coordinator_ns:=/team1 _log_file:="$WORK/master1.log" \
  _send_to:=slave1 _send_count:=300 _send_period:=0.05

count() { local c; c=$(grep -c "$1" "$2" 2>/dev/null); echo "${c:-0}"; }
cut() { ip netns exec "$NS_S" nft -f - <<NFT
table inet coopcut {
  chain input { type filter hook input priority 0; policy drop; iif "lo" accept; }
  chain output { type filter hook output priority 0; policy drop; oif "lo" accept; }
}
NFT
}
uncut() { ip netns exec "$NS_S" nft delete table inet coopcut; }

wait_for 20 '[ "$(count "^TX " "$WORK/master1.log")" -ge 40 ]' || abort transfer "master1 never started sending (see $WORK)"
# --- 1. cut slave1 off for 10 s while master1 keeps sending ------------------------------
cut || abort temporary_cut "nft rule could not be installed"
CUT_AT=$(date +%s.%N)
sleep 1
rx_cut=$(count "^RX " "$WORK/slave1.log")
sleep 9
rx_before_uncut=$(count "^RX " "$WORK/slave1.log")
tx_before_uncut=$(count "^TX " "$WORK/master1.log")
uncut
if [ "$rx_cut" -eq "$rx_before_uncut" ] && [ "$tx_before_uncut" -gt "$rx_cut" ]; then
  check temporary_cut_delays ""
else
  check temporary_cut_delays "slave1 received $rx_cut -> $rx_before_uncut positions while cut off (sent $tx_before_uncut)"
fi
wait_for 30 '[ "$(count "^RX " "$WORK/slave1.log")" -ge 300 ]'
sleep 1
rx=$(grep "^RX master1 " "$WORK/slave1.log" | awk '{print $3}')
expected=$(seq 0 299)
if [ "$rx" = "$expected" ]; then
  check temporary_cut_loses_nothing ""
else
  check temporary_cut_loses_nothing "slave1 got $(echo "$rx" | grep -c .) positions (want 0..299 once, in order); first difference: $(diff <(echo "$rx") <(echo "$expected") | head -3 | tr '\n' ' ')"
fi
nfail=$(count "^FAIL" "$WORK/master1.log")
[ "$nfail" -eq 0 ] && check temporary_cut_no_failure_reported "" || check temporary_cut_no_failure_reported "$nfail failures: $(grep ^FAIL "$WORK/master1.log" | head -2 | tr '\n' ' ')"
down_t=$(awk -v t="$CUT_AT" '$1=="STATUS" && $3=="slave1" && $4=="0" && $2>t {print $2; exit}' "$WORK/master1.log")
up_t=$(awk -v t="$CUT_AT" '$1=="STATUS" && $3=="slave1" && $4=="1" && $2>t {print $2; exit}' "$WORK/master1.log")
if [ -n "$down_t" ] && [ -n "$up_t" ]; then
  check temporary_cut_declared_down_then_up ""
else
  check temporary_cut_declared_down_then_up "team_status did not show slave1 down then up (down '$down_t', up '$up_t')"
fi

# --- 2. cut slave1 off for good ----------------------------------------------------------
cut || abort permanent_cut "nft rule could not be installed"
CUT_AT=$(date +%s.%N)
limit=$(awk -v a=$DOWN_TIMEOUT -v b=$VERIFY 'BEGIN {print a + b + 1.0}')
wait_for 8 "awk -v t=$CUT_AT '\$1==\"STATUS\" && \$3==\"slave1\" && \$4==\"0\" && \$2>t {f=1} END {exit !f}' '$WORK/master1.log'"
down_t=$(awk -v t="$CUT_AT" '$1=="STATUS" && $3=="slave1" && $4=="0" && $2>t {print $2; exit}' "$WORK/master1.log")
if [ -z "$down_t" ]; then
  check permanent_cut_declared_down "slave1 never declared down after the permanent cut"
else
  dt=$(awk -v a="$down_t" -v b="$CUT_AT" 'BEGIN {printf "%.2f", a - b}')
  if awk -v a="$dt" -v b="$limit" 'BEGIN {exit !(a <= b)}'; then
    check permanent_cut_declared_down ""
    echo "     declared down after $dt s (down_timeout $DOWN_TIMEOUT s)"
  else
    check permanent_cut_declared_down "declared down after $dt s, more than $limit s"
  fi
fi
netns_cleanup
trap - EXIT
if report; then
  rm -rf "$WORK"
else
  echo "coordinator_netns: logs kept in $WORK" >&2
  exit 1
fi
