#!/usr/bin/env bash
# The soak run of issue 16: the 10,000-pentagon fill to 1 s with a checkpoint every 0.01 s,
# once uninterrupted and once killed (SIGKILL) at 20 seeded random moments of its run and
# resumed after each, then the two folders' series, checkpoint and picture compared byte for
# byte and the killed folder searched for leftover temporaries. Usage: bench/soak/run.sh [OUT_DIR]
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
# the start of a process (loading the model, reading and restoring a checkpoint): a resume of
# the finished fill, which changes no file
start=$(date +%s.%N)
fill "$out/uninterrupted" --resume > /dev/null
startup=$(echo "$(date +%s.%N) - $start" | bc)
echo "start of a process: ${startup} s wall"
# seeded delays of the start plus 1.5 to 4.5 % of the run: the twenty kills use about 60 % of
# it, so that every one lands while the fill runs, at a different point of a step, a
# checkpoint or a start
RANDOM=16
for k in $(seq 1 "$kills"); do
  r=$((RANDOM % 1000))
  delay=$(echo "scale=3; $startup + $wall * (500 + $r) / 33333" | bc)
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
    # how far the fill had come: the time of its series' last row
    at=$(tail -n 1 "$out/killed/fill.csv" 2>/dev/null | cut -d, -f1 || true)
    echo "kill $k after ${delay} s, the series at t = ${at:-none} s (temporaries left by the kill: $t)"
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
