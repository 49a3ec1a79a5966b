#!/usr/bin/env bash
# Counts the instructions of this checkout's native step against other revisions, on the same
# scenes: each revision's native bench (-O3) replays F frames of the scene file under callgrind
# (valgrind), and again 0 frames; the difference over the difference in frames stepped is the
# frame's instructions (the scene's loading cancels out; the bench's timed frames after the F, a
# number it picks from the time, are counted).
# Instructions hardly vary from run to run, where the time on a shared machine varies by 20%: a
# cost that the timed benchmark cannot resolve still shows here. Prints one line per scene: the
# thousands of instructions per frame of each revision, then this checkout, with the ratio of each
# to the first.
#
#   bash scripts/count-against.sh <rev> [rev ...]            (the four scenes of issue budgets)
#   SCENES="character-92" bash scripts/count-against.sh 47a5293 cb8f002
#
# Frames: 1,200 (600 for cloth-1520, 40 for crowd-1000x100: callgrind runs the step about 50x
# slower). A measurement, not a test.
set -euo pipefail
[ $# -gt 0 ] || { echo "usage: bash scripts/count-against.sh <rev> [rev ...]" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "count-against: valgrind is not installed" >&2; exit 1; }
read -r -a scenes <<<"${SCENES:-octopus-145 character-92 cloth-1520 crowd-1000x100}"
here=$(cd "$(dirname "$0")/.." && pwd)
trees=()
cleanup() { for t in "${trees[@]}"; do git -C "$here" worktree remove --force "$t" >/dev/null 2>&1 || rm -rf "$t"; done; }
trap cleanup EXIT

cd "$here"
benches=()
for rev in "$@"; do
  dir=$(mktemp -d)
  trees+=("$dir")
  git worktree add --detach -f "$dir" "$rev" -q
  cmake -S "$dir/wasm" -B "$dir/build/bench" -DPENDULA_TESTS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$dir/build/bench" --target pendula_bench -j2 >/dev/null
  benches+=("$dir/build/bench/pendula_bench")
done
cmake -S wasm -B build/bench -DPENDULA_TESTS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/bench --target pendula_bench -j2 >/dev/null
benches+=("$here/build/bench/pendula_bench")
mkdir -p build/bench/scenes
node --input-type=module -e "
  import { writeFileSync } from 'node:fs';
  import { sceneByName } from './tests/bench/engine.mjs';
  import { writeScene } from './tests/bench/scene-file.mjs';
  for (const name of process.argv.slice(1)) writeFileSync('build/bench/scenes/' + name + '.txt', writeScene(await sceneByName(name)));
" "${scenes[@]}"

count() {  # instructions of bench $1 replaying scene $2 for $3 frames, and the frames it stepped
  # (the bench steps one more frame to size its timed batches, then at least 20 batches whose size
  # it picks from the time: under callgrind a few frames each, not the same from run to run)
  local out
  out=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$1" "build/bench/scenes/$2.txt" \
    --check-frames "$3" --warmup 0 --seconds 0 2>&1)
  echo "$(grep -o 'Collected : [0-9]*' <<<"$out" | awk '{ print $3 }') $(( $3 + 1 + $(grep -o '"frames_timed":[0-9]*' <<<"$out" | cut -d: -f2) ))"
}
echo "scene (frames): thousands of instructions per frame of $* and this checkout (ratio to the first)"
for scene in "${scenes[@]}"; do
  frames=1200
  [ "$scene" = cloth-1520 ] && frames=600
  [ "$scene" = crowd-1000x100 ] && frames=40
  line="$scene ($frames):"
  first=
  for bench in "${benches[@]}"; do
    read -r i1 f1 < <(count "$bench" "$scene" "$frames")
    read -r i0 f0 < <(count "$bench" "$scene" 0)
    n=$(( (i1 - i0) / (f1 - f0) ))
    [ -n "$first" ] || first=$n
    line="$line $((n / 1000))k ($(awk -v a="$n" -v b="$first" 'BEGIN { printf "%.2f", a / b }'))"
  done
  echo "$line"
done
