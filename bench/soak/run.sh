#!/usr/bin/env bash
# The soak run of issue 16: the 10,000-pentagon fill to 1 s with a checkpoint every 0.01 s,
# once uninterrupted and once killed (SIGKILL) at 20 seeded random moments and resumed after
# each, then the two folders' series, checkpoint and picture compared byte for byte and the
# killed folder searched for leftover temporaries. Usage: bench/soak/run.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/soak}
kills=${KILLS:-20}
cargo build --release -q
bin=target/release/ballast
model=bench/soak/pentagons-10000.toml
rm -rf "$out" && mkdir -p "$out"
fill() { "$bin" -q fill "$model" --out "$1" --checkpoint-every 0.01 "${@:2}"; }
start=$(date +%s.%N)
fill "$out/uninterrupted" > "$out/uninterrupted.txt"
wall=$(echo "$(date +%s.%N) - $start" | bc)
echo "uninterrupted: ${wall} s wall"
# seeded delays of 3 to 3 + wall/10 s: twenty of them cover about the whole run, each one
# past the start (generation or restore) of its process
RANDOM=16
for k in $(seq 1 "$kills"); do
  r=$((RANDOM % 1000))
  delay=$(echo "scale=3; 3 + $wall * $r / 10000" | bc)
  resume=()
  [ -f "$out/killed/checkpoint.mbs" ] && resume=(--resume)
  # the program itself in the background, so that the kill reaches it and not a subshell
  "$bin" -q fill "$model" --out "$out/killed" --checkpoint-every 0.01 "${resume[@]}" \
    > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  if kill -9 "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
    t=$(ls -la "$out/killed" 2>/dev/null | grep -c tmp- || true)
    echo "kill $k after ${delay} s (temporaries left by the kill: $t)"
  else
    wait "$pid" || true
    echo "kill $k: the run had ended after ${delay} s"
  fi
done
fill "$out/killed" --resume > "$out/killed.txt"
status=0
for f in fill.csv checkpoint.mbs final.png; do
  if cmp -s "$out/uninterrupted/$f" "$out/killed/$f"; then
    echo "same bits: $f"
  else
    echo "DIFFERENT: $f"; status=1
  fi
done
left=$(find "$out/killed" -name '.*.tmp-*' | wc -l)
echo "temporaries left after the last resume: $left"
[ "$left" -eq 0 ] || status=1
exit $status
