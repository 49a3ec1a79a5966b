#!/usr/bin/env bash
# Times this checkout against another revision side by side, in one run: both are built (native
# -O3 and the packages over their committed pendula.wasm), then every scene is run N times by
# each, the two taking turns, and each keeps its fastest median (noise only ever adds time).
# Prints one line per scene and engine: old and new medians (us) and their ratio, new / old.
#
#   bash scripts/bench-against.sh <rev> [scene ...]     (default: the four scenes of issue budgets)
#   N=5 S=3 bash scripts/bench-against.sh 47a5293       (5 turns of 3 s each)
#
# Scenes are written by this checkout (tests/bench/scenes.mjs), so both sides replay the same
# file. A benchmark, not a test: nothing here asserts a time.
set -euo pipefail
rev=${1:?usage: bash scripts/bench-against.sh <rev> [scene ...]}
shift
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(octopus-145 character-92 cloth-1520 crowd-1000x100)
N=${N:-3}
S=${S:-2}
here=$(cd "$(dirname "$0")/.." && pwd)
old=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$old" >/dev/null 2>&1 || rm -rf "$old"' EXIT

cd "$here"
git worktree add --detach -f "$old" "$rev" -q
ln -s "$here/node_modules" "$old/node_modules"
for dir in "$here" "$old"; do
  (cd "$dir" && npm run --silent build >/dev/null &&
   cmake -S wasm -B build/bench -DPENDULA_TESTS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null &&
   cmake --build build/bench --target pendula_bench -j2 >/dev/null)
done
mkdir -p build/bench/scenes
node --input-type=module -e "
  import { writeFileSync } from 'node:fs';
  import { sceneByName } from './tests/bench/engine.mjs';
  import { writeScene } from './tests/bench/scene-file.mjs';
  for (const name of process.argv.slice(1)) writeFileSync('build/bench/scenes/' + name + '.txt', writeScene(await sceneByName(name)));
" "${scenes[@]}"

median() { grep -o '"median_us":[0-9.]*' | cut -d: -f2; }
results=$(mktemp)
for scene in "${scenes[@]}"; do
  file="$here/build/bench/scenes/$scene.txt"
  for _ in $(seq "$N"); do
    for side in old new; do
      dir=$old; [ "$side" = new ] && dir=$here
      echo "$scene native $side $("$dir/build/bench/pendula_bench" "$file" --seconds "$S" | median)" >>"$results"
      echo "$scene wasm $side $(cd "$dir" && node tests/bench/wasm.mjs "$file" --seconds "$S" | median)" >>"$results"
    done
  done
done
echo "scene engine: old us -> new us (new / old), fastest of $N turns of ${S} s; old = $rev"
awk '{ k = $1 " " $2 " " $3; if (!(k in m) || $4 < m[k]) m[k] = $4 }
     END { for (k in m) { split(k, a, " "); if (a[3] == "new") {
             o = m[a[1] " " a[2] " old"]; printf "%s %s: %.1f -> %.1f (%.3fx)\n", a[1], a[2], o, m[k], m[k] / o } } }' \
  "$results" | sort
rm -f "$results"
