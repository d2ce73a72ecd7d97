#!/bin/bash
# Cheap end-to-end smoke of the load generator (not a benchmark): a real windlogd without a
# device (it streams the default model, protocol flag "device offline") on an ephemeral loopback
# port, and windlog-loadgen with K=2 for 2 s, which must receive valid frames at >= 20 fps each.
# Usage: smoke_test.sh WINDLOGD LOADGEN. Bounded: 10 s to start, 30 s for the load generator.
set -u
windlogd=$1
loadgen=$2
dir=$(mktemp -d)
pid=
cleanup() {
  if [ -n "$pid" ]; then
    kill "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  fi
  rm -rf "$dir"
}
trap cleanup EXIT

"$windlogd" --config /dev/null --port "$dir/no-device" --db "$dir/smoke.db" \
  --listen 127.0.0.1:0 >"$dir/windlogd.log" 2>&1 &
pid=$!
port=
for _ in $(seq 100); do
  port=$(grep -o 'listening on http://127\.0\.0\.1:[0-9]*' "$dir/windlogd.log" | grep -o '[0-9]*$')
  [ -n "$port" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$port" ]; then
  echo "windlogd did not start listening:" >&2
  cat "$dir/windlogd.log" >&2
  exit 1
fi
timeout 30 "$loadgen" --port "$port" --pid "$pid" --clients 2 --warmup 0.5 --duration 2 \
  --expect-fps 20 >"$dir/loadgen.json"
rc=$?
[ "$rc" -eq 0 ] || { cat "$dir/loadgen.json" "$dir/windlogd.log" >&2; }
exit "$rc"
