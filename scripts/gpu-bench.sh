#!/usr/bin/env bash
# The GL backend on a GPU, inside a fixed budget (8 minutes by default): build (Release), check
# the GL images against the CPU backend on two small views, then time the Table 5.2 grid (every
# technique on power plant v1-v3, atrium v1-v2, hairball fwd/rev, planes fwd/rev) at 1920x1080
# with --backend gl, writing JSON and Markdown into OUTDIR. Each technique is timed with the
# resolve in fragment shaders (the thesis's) and then in compute shaders: compute GPUs such as
# the H100 have few ROPs and slow fragment stages.
#
#   scripts/gpu-bench.sh OUTDIR
#
# Environment (defaults in brackets), e.g. to try it on llvmpipe at a tiny size:
#   GPU_BENCH_SIZE [1920x1080]      the grid's image size
#   GPU_BENCH_CHECK_SIZE [96x54]    the GL-versus-CPU check's image size
#   GPU_BENCH_REPEAT [3] GPU_BENCH_WARMUP [1]
#   GPU_BENCH_RESOLVE [fragment,compute]  the resolve stages to time (--gl-resolve)
#   GPU_BENCH_BUILD_DIR [build-gpu] GPU_BENCH_BUDGET_S [480]
#   GPU_BENCH_ALLOW_SOFTWARE [0]    1: run on a software renderer (llvmpipe) too
#   GPU_BENCH_CLI                   a deepimage binary built elsewhere: skip the build (device
#                                   machines start bare, without a compiler or the libraries)
#   GPU_BENCH_SCENES                override the grid: "scene:view,view scene:view ..."
set -euo pipefail

if [[ $# -ne 1 ]]; then
  echo "usage: $0 OUTDIR" >&2
  exit 2
fi
OUT=$1
SIZE=${GPU_BENCH_SIZE:-1920x1080}
CHECK_SIZE=${GPU_BENCH_CHECK_SIZE:-96x54}
REPEAT=${GPU_BENCH_REPEAT:-3}
WARMUP=${GPU_BENCH_WARMUP:-1}
RESOLVE=${GPU_BENCH_RESOLVE:-fragment,compute}
RESOLVE=${RESOLVE// /}
BUILD=${GPU_BENCH_BUILD_DIR:-build-gpu}
BUDGET=${GPU_BENCH_BUDGET_S:-480}
ALLOW_SOFTWARE=${GPU_BENCH_ALLOW_SOFTWARE:-0}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
START=$SECONDS

log() { printf 'gpu-bench: %s\n' "$*" >&2; }
remaining() { echo $((BUDGET - (SECONDS - START))); }
# Runs a step under what is left of the budget, keeping a margin for the summary. In the
# foreground: in this script's process group, so that whoever kills the script kills it too.
within_budget() {
  local left=$(($(remaining) - 5))
  if ((left <= 0)); then
    log "out of time before: $*"
    return 124
  fi
  timeout --foreground "$left" "$@"
}

mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
cd "$ROOT"

# ---- build ----
if [[ -n ${GPU_BENCH_CLI:-} ]]; then
  CLI=$GPU_BENCH_CLI
  [[ -x $CLI ]] || { log "GPU_BENCH_CLI=$CLI is not an executable"; exit 2; }
  log "using $CLI (no build)"
else
  log "building $BUILD (Release)"
  if ! within_budget cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DDEEPIMAGE_BUILD_TESTS=OFF \
    >"$OUT/build.log" 2>&1 ||
    ! within_budget cmake --build "$BUILD" -j"$(nproc)" --target deepimage >>"$OUT/build.log" 2>&1; then
    tail -20 "$OUT/build.log" >&2
    log "build failed; see $OUT/build.log"
    exit 1
  fi
  CLI=$BUILD/apps/deepimage/deepimage
fi

# ---- device ----
within_budget "$CLI" render --backend gl --scene tori --size 16x16 -q >"$OUT/device-probe.txt" 2>&1 || {
  cat "$OUT/device-probe.txt" >&2
  log "no GL context"
  exit 1
}
DEVICE=$(sed -n 's/.*GL backend (\(.*\)), .* LFB.*/\1/p' "$OUT/device-probe.txt" | head -1)
{
  echo "device: $DEVICE"
  echo "commit: $(git rev-parse HEAD 2>/dev/null || echo unknown)"
  command -v nvidia-smi >/dev/null && nvidia-smi -L 2>/dev/null || true
} >"$OUT/environment.txt"
log "device: $DEVICE"
if [[ $DEVICE != *NVIDIA* && $ALLOW_SOFTWARE != 1 ]]; then
  log "not an NVIDIA GPU ($DEVICE); set GPU_BENCH_ALLOW_SOFTWARE=1 to run anyway"
  exit 3
fi

# ---- GL against the CPU on two small views (bench exits 1 when an image disagrees) ----
for sv in hairball:fwd planes:rev; do
  scene=${sv%%:*} view=${sv#*:}
  log "checking GL against the CPU: $scene $view at $CHECK_SIZE"
  if ! within_budget "$CLI" bench --backend gl --scene "$scene" --view "$view" --size "$CHECK_SIZE" \
    --gl-resolve "$RESOLVE" --repeat 1 --warmup 0 -q --json "$OUT/check-$scene-$view.json" \
    --markdown "$OUT/check-$scene-$view.md" >"$OUT/check-$scene-$view.txt" 2>&1; then
    cat "$OUT/check-$scene-$view.txt" >&2
    log "the GL backend disagrees with the CPU on $scene $view (or ran out of time)"
    exit 1
  fi
done

# ---- the Table 5.2 grid ----
if [[ -n ${GPU_BENCH_SCENES:-} ]]; then
  read -r -a GROUPS_ <<<"$GPU_BENCH_SCENES"
else
  GROUPS_=(powerplant:v1,v2,v3 atrium:v1,v2 hairball:fwd,rev planes:fwd,rev)
  # The atrium needs the Crytek Sponza data; without it the grid goes on without those views.
  if ! within_budget "$CLI" render --scene atrium --size 8x8 -q >"$OUT/atrium-probe.txt" 2>&1; then
    log "atrium data missing: the grid leaves out atrium v1, v2 (see $OUT/atrium-probe.txt)"
    GROUPS_=(powerplant:v1,v2,v3 hairball:fwd,rev planes:fwd,rev)
  fi
fi
: >"$OUT/table-5.2.md"
status=0
parts=()
# The whole grid with one resolve stage, then with the next: if the budget runs out, the
# thesis's fragment resolve is complete and the compute variant partial, not both half done.
IFS=, read -r -a STAGES_ <<<"$RESOLVE"
for stage in "${STAGES_[@]}"; do
  for group in "${GROUPS_[@]}"; do
    scene=${group%%:*} views=${group#*:}
    name=$scene-$stage
    rm -f "$OUT/grid-$name".*  # a reused OUTDIR's last run must not pass for this one
    log "timing $scene $views at $SIZE, $stage resolve ($(remaining) s left)"
    if within_budget "$CLI" bench --backend gl --scene "$scene" --view "$views" --size "$SIZE" \
      --gl-resolve "$stage" --repeat "$REPEAT" --warmup "$WARMUP" -q --json "$OUT/grid-$name.json" \
      --markdown "$OUT/grid-$name.md" >"$OUT/grid-$name.txt" 2>&1; then
      parts+=("$OUT/grid-$name.json")
    else
      rc=$?
      status=1
      log "$scene ($stage) failed (exit $rc); see $OUT/grid-$name.txt"
      [[ -f $OUT/grid-$name.json ]] && parts+=("$OUT/grid-$name.json")
    fi
    if [[ -f $OUT/grid-$name.md ]]; then
      printf '## %s, %s resolve\n\n' "$scene" "$stage" >>"$OUT/table-5.2.md"
      cat "$OUT/grid-$name.md" >>"$OUT/table-5.2.md"
      printf '\n' >>"$OUT/table-5.2.md"
    fi
  done
done

# One JSON for the grid: the device, the size, and every row.
python3 - "$OUT/table-5.2.json" "$DEVICE" "$SIZE" "${parts[@]}" <<'PY'
import json, sys
out, device, size, *parts = sys.argv[1:]
rows = []
for p in parts:
    with open(p) as f:
        rows += json.load(f).get("rows", [])
with open(out, "w") as f:
    json.dump({"device": device, "size": size, "backend": "gl", "rows": rows}, f, indent=2)
PY
{
  printf '# Table 5.2 on the GL backend\n\n'
  printf -- '- device: %s\n- size: %s, %s warm-up + %s timed frames, medians\n' "$DEVICE" "$SIZE" \
    "$WARMUP" "$REPEAT"
  printf -- '- times: GPU timer queries per stage; shader compiles, geometry upload and the image\n'
  printf -- '  read-back are left out; the counts stay on the GPU, and the few words of their summary\n'
  printf -- '  (peak, BMA intervals) and the PRESORT template total read back are in\n'
  printf -- '- resolve stages: %s, one after the other (rows marked (compute) ran as compute shaders)\n' \
    "$RESOLVE"
  printf -- '- every image checked against the CPU reference (NOT EXACT marks a disagreement)\n'
  printf -- '- wall time of this script: %s s\n\n' "$((SECONDS - START))"
  cat "$OUT/table-5.2.md"
} >"$OUT/README.md"
log "wrote $OUT/README.md, $OUT/table-5.2.md and $OUT/table-5.2.json in $((SECONDS - START)) s"
exit $status
