#!/usr/bin/env bash
# Builds the deep OpenEXR reader's libFuzzer target with clang (ASan + UBSan) and runs it for a
# fixed time from a seed corpus of files deepimage writes. Run by `make test` through CTest.
#
#   scripts/fuzz-deep-exr.sh DEEPIMAGE_BINARY WORK_DIR [SECONDS]
set -euo pipefail

cli=$1
work=$2
seconds=${3:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
# Seeds are made afresh and new inputs go to a folder emptied each run: with a fixed -seed the
# run explores the same inputs in the same order every time, so the test is repeatable.
rm -rf "$work/corpus" "$work/seeds"
mkdir -p "$work/corpus" "$work/seeds"

for tool in clang++ pkg-config; do
  command -v "$tool" > /dev/null || { echo "fuzz: $tool not found (scripts/install-deps.sh)" >&2; exit 1; }
done

# Seeds: small real deep files, scanline, float and half.
"$cli" render --scene tori --size 24x16 -q --deep-out "$work/seeds/tori.exr" > /dev/null
"$cli" render --scene planes --view rev --size 16x12 -q --deep-out "$work/seeds/planes.exr" \
  --deep-half > /dev/null

binary="$work/deep-exr-fuzzer"
# The reader and what it links; the binary is rebuilt when any of them, or a header, changed.
sources=("$root/fuzz/DeepExrFuzzer.cpp" "$root/src/io/DeepExrReader.cpp"
         "$root/src/deep/DeepImage.cpp" "$root/src/deep/DepthComplexity.cpp"
         "$root/src/io/AtomicFile.cpp" "$root/src/io/VolumeSamples.cpp"
         "$root/src/io/DeepMerge.cpp")
stale=0
[[ -x "$binary" ]] || stale=1
for f in "${sources[@]}" "$root"/include/deepimage/*.h "$root"/src/io/*.h; do
  [[ -e "$f" && "$f" -nt "$binary" ]] && stale=1
done
if (( stale )); then
  # shellcheck disable=SC2046
  clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$root/include" -I"$root/src" $(pkg-config --cflags OpenEXR) \
    "${sources[@]}" $(pkg-config --libs OpenEXR) -ltbb -o "$binary"
fi

# rss_limit_mb and malloc_limit_mb make an unbounded allocation a failure, not a slow machine.
"$binary" "$work/corpus" "$work/seeds" -seed=1 -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -timeout=10 -print_final_stats=1 2>&1 | tail -n 12
status=${PIPESTATUS[0]}
echo "fuzz: deep OpenEXR reader ran ${seconds}s, exit status $status"
exit "$status"
