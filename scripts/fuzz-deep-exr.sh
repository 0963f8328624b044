#!/usr/bin/env bash
# Builds libFuzzer targets with clang (ASan + UBSan) for the readers of hostile input, and runs
# each for a fixed time from a seed corpus: the deep OpenEXR reader (most of the time), the glTF
# checker and the JSON scene loader. Run by `make test` through CTest.
#
#   scripts/fuzz-deep-exr.sh DEEPIMAGE_BINARY WORK_DIR [SECONDS] [LIBDEEPIMAGE]
#
# SECONDS (default 20) is the total: 60% to the deep reader, 20% to each checker. The two
# checkers link the rest of the library from LIBDEEPIMAGE (the build's libdeepimage.a, not
# instrumented: coverage and sanitizers see the checker's own code); without it they are skipped.
set -euo pipefail

cli=$1
work=$2
seconds=${3:-20}
library=${4:-}
root=$(cd "$(dirname "$0")/.." && pwd)
deepSeconds=$(( seconds * 6 / 10 ))
checkerSeconds=$(( (seconds - deepSeconds) / 2 ))
(( checkerSeconds >= 1 )) || checkerSeconds=1
# Seeds are made afresh and new inputs go to a folder emptied each run: with a fixed -seed the
# run explores the same inputs in the same order every time, so the test is repeatable.
rm -rf "$work/corpus" "$work/seeds" "$work/gltf-corpus" "$work/gltf-seeds" \
  "$work/scene-corpus" "$work/scene-seeds"
mkdir -p "$work/corpus" "$work/seeds" "$work/gltf-corpus" "$work/gltf-seeds" \
  "$work/scene-corpus" "$work/scene-seeds"

for tool in clang++ pkg-config; do
  command -v "$tool" > /dev/null || { echo "fuzz: $tool not found (scripts/install-deps.sh)" >&2; exit 1; }
done

# Seeds: small real deep files, scanline, float and half.
"$cli" render --scene tori --size 24x16 -q --deep-out "$work/seeds/tori.exr" > /dev/null
"$cli" render --scene planes --view rev --size 16x12 -q --deep-out "$work/seeds/planes.exr" \
  --deep-half > /dev/null

# glTF seeds: a quad in an embedded buffer, placed by two nodes, and nodes sharing a child.
quad='AAAAAAAAAAAAAAAAAAAAQAAAAAAAAAAAAAAAQAAAgD8AAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAAAAAAAgD8AAIA/AAAAAAAAgD8AAAEAAgAAAAIAAwA='
gltfHead='{"asset":{"version":"2.0"},"buffers":[{"byteLength":92,"uri":"data:application/octet-stream;base64,'"$quad"'"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
{"buffer":0,"byteOffset":80,"byteLength":12,"byteStride":2}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[2,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"mode":4}]}],'
printf '%s' "$gltfHead"'"nodes":[{"children":[1,2],"translation":[1,2,3]},{"mesh":0},{"mesh":0,"scale":[2,2,2]}],"scenes":[{"nodes":[0]}],"scene":0}' \
  > "$work/gltf-seeds/quad.gltf"
printf '%s' "$gltfHead"'"nodes":[{"children":[1,1]},{"children":[2,2]},{"mesh":0}],"scenes":[{"nodes":[0]}]}' \
  > "$work/gltf-seeds/shared.gltf"
# JSON scene seeds: every section, objects naming the mesh beside the scene and a library scene.
cat > "$work/scene-seeds/full.json" <<'JSON'
{"name": "s", "size": [64, 48], "background": [0.1, 0.2, 0.3, 1], "light": {"direction": [0, -1, 0],
 "color": [1, 1, 1], "ambient": [0.1, 0.1, 0.1]},
 "materials": [{"name": "glass", "color": [0.5, 0.5, 1, 0.8], "opacity": 0.25}],
 "objects": [{"mesh": "tri.obj"}, {"mesh": "tri.obj", "material": "glass",
   "transform": {"translate": [1, 2, 3], "rotate": [0, 90, 0], "scale": 2}},
  {"mesh": "tri.obj", "transform": {"rotate": {"axis": [0, 0, 1], "angle": 90}, "scale": [1, 2, 3]}},
  {"mesh": "tri.obj", "matrix": [1, 0, 0, 5, 0, 1, 0, 6, 0, 0, 1, 7, 0, 0, 0, 1]},
  {"library": "planes"}],
 "views": [{"name": "front", "eye": [0, 0, 5], "target": [0, 0, 0], "fov": 40},
  {"name": "top", "projection": "orthographic", "eye": [0, 10, 0], "target": [0, 0, 0],
   "up": [0, 0, -1], "height": 4, "near": 1, "far": 20}]}
JSON
printf '%s' '{"objects": [{"mesh": "tri.obj"}]}' > "$work/scene-seeds/minimal.json"

# Builds $1 from the sources after it when any of them, or a header, is newer than the binary.
build() {
  local binary=$1
  shift
  local stale=0
  [[ -x "$binary" ]] || stale=1
  for f in "$@" "$root"/include/deepimage/*.h "$root"/src/io/*.h "$root"/src/scene/loaders/*.h; do
    [[ -e "$f" && "$f" -nt "$binary" ]] && stale=1
  done
  if (( stale )); then
    # shellcheck disable=SC2046
    clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
      -I"$root/include" -I"$root/src" $(pkg-config --cflags OpenEXR stb) "$@" \
      $(pkg-config --libs OpenEXR) -ltbb -o "$binary"
  fi
}

# rss_limit_mb and malloc_limit_mb make an unbounded allocation a failure, not a slow machine.
fuzz() {
  local binary=$1 corpus=$2 seeds=$3 time=$4 name=$5
  local status=0
  "$binary" "$corpus" "$seeds" -seed=1 -max_total_time="$time" -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 > "$work/${binary##*/}.log" 2>&1 || status=$?
  tail -n 12 "$work/${binary##*/}.log"
  echo "fuzz: $name ran ${time}s, exit status $status"
  return "$status"
}

build "$work/deep-exr-fuzzer" "$root/fuzz/DeepExrFuzzer.cpp" "$root/src/io/DeepExrReader.cpp" \
  "$root/src/deep/DeepImage.cpp" "$root/src/deep/DepthComplexity.cpp" \
  "$root/src/io/AtomicFile.cpp" "$root/src/io/VolumeSamples.cpp" "$root/src/io/DeepMerge.cpp" \
  "$root/src/io/DeepExrCamera.cpp" "$root/src/scene/Camera.cpp"
status=0
fuzz "$work/deep-exr-fuzzer" "$work/corpus" "$work/seeds" "$deepSeconds" "deep OpenEXR reader" \
  || status=$?

if [[ -z "$library" ]]; then
  echo "fuzz: no libdeepimage.a given: the glTF and JSON scene checkers are not fuzzed" >&2
  exit "$status"
fi
# The checkers' own code is instrumented; what they call (assimp's import, the procedural
# scenes) comes from the library as built.
loaders=("$root/src/scene/loaders/GltfCheck.cpp" "$root/src/scene/loaders/ReferencedFiles.cpp"
         "$root/src/scene/loaders/TextureLoader.cpp")
# shellcheck disable=SC2046
link=("$library" $(pkg-config --libs assimp stb libpng) -lembree3)
CHECKER_LINK="${link[*]}"
buildChecker() {
  local binary=$1
  shift
  # shellcheck disable=SC2086
  build "$binary" "$@" $CHECKER_LINK
}
buildChecker "$work/gltf-fuzzer" "$root/fuzz/GltfCheckFuzzer.cpp" "${loaders[@]}"
fuzz "$work/gltf-fuzzer" "$work/gltf-corpus" "$work/gltf-seeds" "$checkerSeconds" \
  "glTF checker" || status=$?
buildChecker "$work/scene-fuzzer" "$root/fuzz/JsonSceneFuzzer.cpp" "${loaders[@]}" \
  "$root/src/scene/loaders/JsonSceneLoader.cpp" "$root/src/scene/loaders/ObjCheck.cpp"
fuzz "$work/scene-fuzzer" "$work/scene-corpus" "$work/scene-seeds" "$checkerSeconds" \
  "JSON scene loader" || status=$?
exit "$status"
