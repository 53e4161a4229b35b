#!/usr/bin/env bash
# Multi-host test of the coordinator (issue 4): robots as separate hosts in network namespaces
# created here (ip netns + veth + a bridge in its own namespace), one ROS master.
#   host m1 (10.231.N.2): roscore, coordinator /team1, master1 (sends 300 positions to slave1)
#   host s1 (10.231.N.3): slave1
# 1. slave1 is cut off with nftables for 10 s while master1 sends: it is declared down, then up,
#    and receives every position exactly once, in order; nothing is reported failed.
# 2. slave1 is cut off for good: declared down within down_timeout (+ one VERIFY period).
# Writes a JUnit file ($1, default build dir). Needs root and ip/nft: fails loudly otherwise.
# Everything it creates (namespaces, processes) is removed on exit, also on failure.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
XML="${1:-${COOP_BUILD:-$ROOT/build}/test_results/coop_mapping/coordinator_netns.xml}"
mkdir -p "$(dirname "$XML")"
START=$(date +%s.%N)
declare -a CASES=()  # "name|failure message or empty"
report() {
  local n=0 f=0 body="" name msg
  for c in "${CASES[@]}"; do
    name="${c%%|*}"; msg="${c#*|}"; n=$((n + 1))
    if [ -n "$msg" ]; then
      f=$((f + 1))
      msg=$(printf '%s' "$msg" | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g; s/"/\&quot;/g')
      body+="  <testcase classname=\"coordinator_netns\" name=\"$name\"><failure message=\"$msg\">$msg</failure></testcase>"$'\n'
    else
      body+="  <testcase classname=\"coordinator_netns\" name=\"$name\"/>"$'\n'
    fi
  done
  local t; t=$(awk -v a="$(date +%s.%N)" -v b="$START" 'BEGIN {printf "%.3f", a - b}')
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="coordinator_netns" tests="%d" failures="%d" errors="0" time="%s">\n%s</testsuite>\n' \
    "$n" "$f" "$t" "$body" >"$XML"
  echo "coordinator_netns: $((n - f)) of $n passed ($XML)"
  [ "$f" -eq 0 ]
}
check() { CASES+=("$1|$2"); [ -z "$2" ] && echo "ok   $1" || echo "FAIL $1: $2" >&2; }
abort() { check "${1}" "${2}"; cleanup; trap - EXIT; report; echo "coordinator_netns: logs kept in $WORK" >&2; exit 1; }

ID=$(( $$ % 200 + 20 ))
NS_M="cm${ID}m1"; NS_S="cm${ID}s1"; NS_B="cm${ID}br"
NET="10.231.$ID"
WORK=$(mktemp -d /tmp/coordinator_netns.XXXXXX)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null; done
  sleep 1
  for ns in "$NS_M" "$NS_S" "$NS_B"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null
  done
}
trap 'cleanup' EXIT
trap 'abort interrupted "killed by a signal"' INT TERM

[ "$(id -u)" = 0 ] || abort setup "needs root for ip netns (running as uid $(id -u))"
command -v ip >/dev/null && command -v nft >/dev/null || abort setup "ip or nft not installed"
: "${COOP_BUILD:=$ROOT/build}"
BIN="$COOP_BUILD/devel/lib/coop_mapping"
[ -x "$BIN/coordinator" ] && [ -x "$BIN/coordinator_echo" ] || abort setup "coordinator/coordinator_echo not built in $BIN"
[ -f "$COOP_BUILD/devel/setup.bash" ] || abort setup "no devel space in $COOP_BUILD"

# --- network: bridge in its own namespace, one veth per host ------------------------------
ip netns add "$NS_B" && ip netns add "$NS_M" && ip netns add "$NS_S" || abort setup "ip netns add failed"
ip -n "$NS_B" link add br0 type bridge && ip -n "$NS_B" link set br0 up && ip -n "$NS_B" link set lo up || abort setup "bridge"
i=2
for ns in "$NS_M" "$NS_S"; do
  ip link add "v${ID}h$i" netns "$ns" type veth peer name "v${ID}b$i" netns "$NS_B" || abort setup "veth for $ns"
  ip -n "$NS_B" link set "v${ID}b$i" master br0 up
  ip -n "$ns" addr add "$NET.$i/24" dev "v${ID}h$i"
  ip -n "$ns" link set "v${ID}h$i" up
  ip -n "$ns" link set lo up
  i=$((i + 1))
done

# --- processes ---------------------------------------------------------------------------
MASTER_URI="http://$NET.2:11311"
run_on() {  # run_on <ns> <ip> <log> <cmd...>
  local ns=$1 addr=$2 log=$3; shift 3
  ip netns exec "$ns" env -u ROS_HOSTNAME ROS_IP="$addr" ROS_MASTER_URI="$MASTER_URI" \
    ROS_HOME="$WORK/ros_$ns" ROS_LOG_DIR="$WORK/log_$ns" PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH" \
    bash -c "source '$COOP_BUILD/devel/setup.bash'; exec \"\$@\"" _ "$@" >"$log" 2>&1 &
  PIDS+=($!)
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
wait_for() {  # wait_for <seconds> <shell condition>
  local end=$(( $(date +%s) + $1 ))
  while [ "$(date +%s)" -lt "$end" ]; do eval "$2" && return 0; sleep 0.1; done
  eval "$2"
}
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
cleanup
trap - EXIT
if report; then
  rm -rf "$WORK"
else
  echo "coordinator_netns: logs kept in $WORK" >&2
  exit 1
fi
