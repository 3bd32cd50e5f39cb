#!/usr/bin/env bash
# Sourced by the multi-process LCM tests (lcm_netns_test.sh, lcm_two_hosts_test.sh): the processes
# and namespaces a test makes, removed on exit, failure and signals; fail; wait_ready.
namespaces=()
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  for ns in "${namespaces[@]}"; do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Waits (up to 60 s) until every given stderr file of `asv node` says "ready".
wait_ready() {
  for f in "$@"; do
    for _ in $(seq 600); do grep -q ': ready' "$f" 2>/dev/null && break; sleep 0.1; done
    grep -q ': ready' "$f" || fail "node not ready after 60 s: $(cat "$f")"
  done
}
