#!/usr/bin/env bash
# How the suite was tested: puts one-line bugs ("mutants") into a copy of the tree, one at a
# time, rebuilds the copy (ccache; a mutant touches one file, so a few objects rebuild) and
# runs the test families that claim to cover that code. Prints a table of which tests caught
# each mutant, in Markdown, for docs/TESTING.md. Run by hand, not by make test (minutes per
# mutant on 2 cores with llvmpipe):
#   scripts/mutation-check.sh [WORK_DIR] [MUTANT_NAME...]
# WORK_DIR (default /tmp/deepimage-mutants) keeps the copy and its build between runs. The
# copy is of HEAD (git archive); the source tree is not touched.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-/tmp/deepimage-mutants}
shift $(($# ? 1 : 0))
only=("$@")
jobs=${JOBS:-$(nproc)}
tree="$work/tree"
build="$tree/build"
log="$work/log"
mkdir -p "$work" "$log"

# The copy reads the same data set as the tree it came from.
if [[ -z ${DEEPIMAGE_DATA:-} && -d "$root/../shared/data" ]]; then
  DEEPIMAGE_DATA=$(cd "$root/../shared/data" && pwd)
  export DEEPIMAGE_DATA
fi
# The copy's compile lines, relative to its root, then match the tree's in the cache.
export CCACHE_BASEDIR="$work"
export CMAKE_CXX_COMPILER_LAUNCHER=ccache CMAKE_C_COMPILER_LAUNCHER=ccache

# name @ file @ the line as it is (an exact, unique substring) @ the line mutated @ the ctest
# regex of the families that claim to cover it @ what the bug is
# The families, by ctest regex. The slowest runs are left out to keep a mutant to minutes on
# 2 cores: LfbScene's hairball and power plant, and the GL grid's four heaviest views (atrium,
# planes, power plant, hairball: ten minutes each on llvmpipe when the machine is busy).
lfbScene='ThesisScenes/LfbScene\.[A-Za-z]+/(grids|planes|tori|smoke|fence|atrium|dragon|bunny) '
glGrid='ThesisScenes/GlBackend\.[A-Za-z]+/(tori|grids|fence)_'
cpu="^(Lfb|Technique)\.|^$lfbScene"

# name @ file @ the line as it is (an exact, unique substring) @ the line mutated @ the ctest
# regex of the families that claim to cover it @ what the bug is
mutants=(
  "ims-swap-farthest@src/sort/ScalarSorts.h@    mergeSort(keys, n, scratch);@    mergeSort(keys, n, scratch), std::swap(keys[n - 1], keys[n - 2]);@^Technique\.|^$lfbScene@the IMS kernel swaps the two farthest fragments of lists over 32"
  "ll-last-node@src/lfb/LinkedListLfb.cpp@  for (size_t i = 0; i < fit; ++i) {@  for (size_t i = 0; i < fit - (first + fit == mCapacity); ++i) {@$cpu|^Determinism\.@the linked-list LFB never links the last node of an exactly sized allocation"
  "bf-keeps-first@src/lfb/BruteForceLfb.cpp@    if (pf.fragment.key() < layers[farthest].key()) layers[farthest] = pf.fragment;@    if (pf.fragment.key() > layers[farthest].key()) layers[farthest] = pf.fragment;@$cpu@the brute-force LFB keeps the first fragments past its layers, not the nearest"
  "presort-last-key@src/resolve/Presort.h@    for (uint32_t i = 1; i < n; ++i) {@    for (uint32_t i = 1; i + 1 < n; ++i) {@^Technique\.|^$lfbScene@PRESORT neither checks nor writes the last key of a template"
  "gl-background-1000@src/gl/shaders/resolve.glsl@  if (count == 0u) return uBackground;@  if (count == 0u || pixel == 1000u) return uBackground;@^$glGrid|^(GlBackendOptions|GlCli)\.@the GL resolve returns the background for pixel 1000 (both resolve stages)"
  "gl-export-depth@src/gl/shaders/lfb_export.comp@exportData[o++] = lfbLoad(it);@exportData[o++] = lfbLoad(it) + uvec2(0u, pixel == 1000u ? 1u : 0u);@^$glGrid|^GlBackendOptions\.(CountSummary|Dispatches)@the GL deep read-back moves pixel 1000's depths by one float step"
)

selected() {
  ((${#only[@]} == 0)) && return 0
  local n
  for n in "${only[@]}"; do [[ $n == "$1" ]] && return 0; done
  return 1
}

# A fresh copy of HEAD, then one configure and build (the first run builds everything).
echo "mutation-check: copying HEAD of $root to $tree" >&2
# Files whose content changed are copied, the rest keep their times: the build stays current.
rm -rf "$work/head" && mkdir -p "$work/head" "$tree"
git -C "$root" archive --format=tar HEAD | tar -x -C "$work/head"
(cd "$work/head" && find . -type f) | while read -r f; do
  cmp -s "$work/head/$f" "$tree/$f" || { mkdir -p "$(dirname "$tree/$f")" && cp "$work/head/$f" "$tree/$f"; }
done
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$tree" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    >"$log/configure.log" 2>&1 ||
    { cat "$log/configure.log"; exit 1; }
fi
echo "mutation-check: building the unmutated copy (log: $log/build.log)" >&2
targets=(--target deepimage deepimage_tests)  # what the families run: the tests and the CLI
cmake --build "$build" -j"$jobs" "${targets[@]}" >"$log/build.log" 2>&1 ||
  { tail -30 "$log/build.log"; exit 1; }

# Applies (or with "revert", undoes) a mutant's one-line change; fails unless the line is there
# exactly once, so a mutant that no longer applies is reported, not silently skipped.
edit() {
  python3 - "$tree/$1" "$2" "$3" <<'PY'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
if text.count(old) != 1:
    sys.exit(f"{path}: the line to mutate occurs {text.count(old)} times: {old!r}")
open(path, "w").write(text.replace(old, new))
PY
}

table=()
for m in "${mutants[@]}"; do
  IFS='@' read -r name file from to regex what <<<"$m"
  selected "$name" || continue
  echo "mutation-check: $name: $what" >&2
  edit "$file" "$from" "$to"
  start=$SECONDS
  if ! cmake --build "$build" -j"$jobs" "${targets[@]}" >"$log/$name.build.log" 2>&1; then
    edit "$file" "$to" "$from"
    table+=("| $what | (does not build: $log/$name.build.log) | | |")
    continue
  fi
  junit="$log/$name.junit.xml"
  (cd "$build" && ctest -R "$regex" -j"$jobs" --output-junit "$junit" >"$log/$name.ctest.log" 2>&1) || true
  edit "$file" "$to" "$from"
  # Caught: the failing tests of the families run; passed: the others (with how many).
  read -r caught passed skipped < <(python3 - "$junit" <<'PY'
import sys
import xml.etree.ElementTree as ET
failed, ok, skipped = [], 0, 0
for case in ET.parse(sys.argv[1]).getroot().iter("testcase"):
    status = case.get("status")
    if status == "fail":
        failed.append(case.get("name").split(" ")[0])
    elif case.find("skipped") is not None:
        skipped += 1
    else:
        ok += 1
print(",".join(failed) or "-", ok, skipped)
PY
  )
  # Parameterised runs by their suite and parameter alone, to keep the table readable.
  caught=$(sed -E 's#ThesisScenes/(LfbScene|GlBackend)\.[A-Za-z]+/#\1/#g' <<<"$caught")
  caughtText=${caught//,/, }
  [[ $caught == - ]] && caughtText="**nothing**"
  table+=("| $what | $caughtText | $passed passed, $skipped skipped | $((SECONDS - start)) s |")
  echo "mutation-check: $name: caught by ${caughtText} ($passed passed)" >&2
done
# The copy is left unmutated, ready for the next run.
cmake --build "$build" -j"$jobs" "${targets[@]}" >"$log/rebuild.log" 2>&1 || true

echo
echo "| mutant | failing tests (caught it) | other tests of the families run | build + tests |"
echo "| --- | --- | --- | ---: |"
printf '%s\n' "${table[@]}"
