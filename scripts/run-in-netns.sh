#!/usr/bin/env bash
# Runs a command inside a fresh network namespace with only loopback (multicast routed on lo), so
# LCM udpm traffic never reaches the host's interfaces. The namespace is deleted on exit, failure
# or SIGINT/SIGTERM. Needs root (or sudo) and iproute2.
#   scripts/run-in-netns.sh asv launch --lcm-url 'udpm://239.255.76.67:7667?ttl=0' --until-converged
set -euo pipefail
if [ $# -eq 0 ]; then
  echo "usage: $0 COMMAND [ARGS...]" >&2
  exit 2
fi
sudo=()
[ "$(id -u)" -eq 0 ] || sudo=(sudo)
command -v ip >/dev/null || { echo "run-in-netns: 'ip' not found (apt-get install iproute2)" >&2; exit 2; }
ns="asv$$_$RANDOM"
cleanup() { "${sudo[@]}" ip netns del "$ns" 2>/dev/null || true; }
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT
"${sudo[@]}" ip netns add "$ns"
"${sudo[@]}" ip -n "$ns" link set lo up
"${sudo[@]}" ip -n "$ns" route add 224.0.0.0/4 dev lo
# The namespace has its own sysctls: let sockets ask for big receive buffers (camera frames).
"${sudo[@]}" ip netns exec "$ns" sysctl -q -w net.core.rmem_max=8388608 2>/dev/null || true
"${sudo[@]}" ip netns exec "$ns" "$@"
