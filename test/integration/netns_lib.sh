# Shared by the multi-host tests (coordinator_netns.sh, scenario_netns.sh): each robot is a
# host in its own network namespace, made here (ip netns + veth + a bridge in a namespace of
# its own), a JUnit file as the result. Needs root and iproute2. Source it, then:
#   netns_init <suite> <junit.xml>        start the suite (cases via check, end via report)
#   netns_add_hosts <tag> <net> <n>       n hosts <tag>h2.. at <net>.2.. (sets NETNS_HOSTS)
#   netns_cleanup                         kill every process of the hosts, delete them
# Only the test's own namespaces are ever touched; everything is removed on exit.
NETNS_PIDS=()
NETNS_ALL=()
NETNS_HOSTS=()
declare -a NETNS_CASES=()  # "name|failure message or empty"

netns_init() {
  NETNS_SUITE=$1
  NETNS_XML=$2
  NETNS_START=$(date +%s.%N)
  mkdir -p "$(dirname "$NETNS_XML")"
}

check() {  # check <case> <failure message, empty when it passed>
  NETNS_CASES+=("$1|$2")
  if [ -z "$2" ]; then echo "ok   $1"; else echo "FAIL $1: $2" >&2; fi
}

report() {  # writes the JUnit file; returns non-zero when a case failed
  local n=0 f=0 body="" name msg c t
  for c in "${NETNS_CASES[@]}"; do
    name="${c%%|*}"; msg="${c#*|}"; n=$((n + 1))
    if [ -n "$msg" ]; then
      f=$((f + 1))
      msg=$(printf '%s' "$msg" | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g; s/"/\&quot;/g')
      body+="  <testcase classname=\"$NETNS_SUITE\" name=\"$name\"><failure message=\"$msg\">$msg</failure></testcase>"$'\n'
    else
      body+="  <testcase classname=\"$NETNS_SUITE\" name=\"$name\"/>"$'\n'
    fi
  done
  t=$(awk -v a="$(date +%s.%N)" -v b="$NETNS_START" 'BEGIN {printf "%.3f", a - b}')
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="%s" tests="%d" failures="%d" errors="0" time="%s">\n%s</testsuite>\n' \
    "$NETNS_SUITE" "$n" "$f" "$t" "$body" >"$NETNS_XML"
  echo "$NETNS_SUITE: $((n - f)) of $n passed ($NETNS_XML)"
  [ "$f" -eq 0 ]
}

netns_cleanup() {
  local p ns
  for p in "${NETNS_PIDS[@]}"; do kill -INT "$p" 2>/dev/null; done
  [ ${#NETNS_PIDS[@]} -gt 0 ] && sleep 1
  for ns in "${NETNS_ALL[@]}"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null
  done
  return 0
}

netns_add_hosts() {  # netns_add_hosts <tag> <net, e.g. 10.231.7> <number of hosts>
  local tag=$1 net=$2 n=$3 i ns br="${1}br"
  ip netns add "$br" || return 1
  NETNS_ALL+=("$br")
  ip -n "$br" link add br0 type bridge && ip -n "$br" link set br0 up && ip -n "$br" link set lo up || return 1
  for i in $(seq 2 $((n + 1))); do
    ns="${tag}h$i"
    ip netns add "$ns" || return 1
    NETNS_ALL+=("$ns")
    NETNS_HOSTS+=("$ns")
    ip link add "v${tag}h$i" netns "$ns" type veth peer name "v${tag}b$i" netns "$br" || return 1
    ip -n "$br" link set "v${tag}b$i" master br0 up
    ip -n "$ns" addr add "$net.$i/24" dev "v${tag}h$i"
    ip -n "$ns" link set "v${tag}h$i" up
    ip -n "$ns" link set lo up
  done
}

wait_for() {  # wait_for <seconds> <shell condition>
  local end=$(( $(date +%s) + $1 ))
  while [ "$(date +%s)" -lt "$end" ]; do eval "$2" && return 0; sleep 0.1; done
  eval "$2"
}
