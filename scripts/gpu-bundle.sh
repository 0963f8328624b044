#!/usr/bin/env bash
# Packs a built deepimage for a bare GPU machine (no compiler, no libraries, no network): the
# binary, the shared libraries it loads that are not the C runtime or the GL loaders, and the
# GLVND loader packages, with a launcher that runs scripts/gpu-bench.sh on them.
#
#   scripts/gpu-bundle.sh [BINARY] [BUNDLE]   (defaults: build/apps/deepimage/deepimage, .gpu)
#
# Then, on the GPU machine, from the repository root (BUNDLE is git-ignored: a device run must
# name it in its carry list to take it along):
#   .gpu/run.sh OUTDIR      unpacks, installs the GL loaders if the machine lacks them, and
#                           runs scripts/gpu-bench.sh OUTDIR with the bundled binary
# The GL and EGL loaders are never bundled: the driver's vendor libraries plug into the
# machine's own GLVND, and the Debian packages are installed only where libEGL.so.1 is absent.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${1:-$ROOT/build/apps/deepimage/deepimage}
BUNDLE=${2:-$ROOT/.gpu}
[[ -x $BIN ]] || {
  echo "gpu-bundle: $BIN is not an executable (build first: make demo)" >&2
  exit 2
}
command -v ldd >/dev/null || {
  echo "gpu-bundle: ldd is missing" >&2
  exit 2
}

rm -rf "$BUNDLE"
mkdir -p "$BUNDLE/stage/lib" "$BUNDLE/debs"
cp "$BIN" "$BUNDLE/stage/deepimage"
# Everything ldd resolves except the C runtime (the target's glibc is at least as new) and the
# GL/EGL loaders (they must be the target's, to find its driver).
ldd "$BIN" | awk '$3 ~ /^\// {print $3}' | while read -r lib; do
  case $(basename "$lib") in
    libc.so.* | libm.so.* | libdl.so.* | libpthread.so.* | librt.so.* | ld-linux*) ;;
    libEGL.so.* | libGL.so.* | libGLX.so.* | libGLdispatch.so.* | libOpenGL.so.* | libGLES*) ;;
    *) cp -L "$lib" "$BUNDLE/stage/lib/" ;;
  esac
done
tar -C "$BUNDLE/stage" -cJf "$BUNDLE/deepimage.tar.xz" .
rm -rf "$BUNDLE/stage"

# The GLVND loaders, as Debian packages for amd64 (unpacked there only when missing).
lists=$(mktemp -d)
apt_opts=(-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 "-oDir::State::Lists=$lists")
mkdir -p "$lists/partial"
if apt-get "${apt_opts[@]}" update >/dev/null 2>&1 &&
  (cd "$BUNDLE/debs" && apt-get "${apt_opts[@]}" download libegl1 libglvnd0 libopengl0 libgl1 \
    libglx0 libgles2 >/dev/null 2>&1); then
  :
else
  echo "gpu-bundle: could not download the GLVND packages; the bundle relies on the target's" >&2
fi
rm -rf "$lists"

cat >"$BUNDLE/run.sh" <<'RUN'
#!/usr/bin/env bash
# Runs scripts/gpu-bench.sh with the bundled deepimage (see scripts/gpu-bundle.sh). OUTDIR gets
# three files (a device run brings back only a few): README.md and table-5.2.json, the results,
# and gpu-bench.tar.gz, everything the script wrote (logs, checks, each group's tables).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
[[ $# -eq 1 ]] || { echo "usage: $0 OUTDIR" >&2; exit 2; }
mkdir -p "$1"
DEST=$(cd "$1" && pwd)
UNPACKED=$(mktemp -d)
tar -C "$UNPACKED" -xJf "$HERE/deepimage.tar.xz"
if ! ldconfig -p | grep -q 'libEGL.so.1 '; then
  for deb in "$HERE"/debs/*.deb; do dpkg -x "$deb" /; done
  ldconfig
fi
# NVIDIA's vendor files, where the driver is mounted rather than installed.
nv=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
if [[ -f $nv && -z ${__EGL_VENDOR_LIBRARY_FILENAMES:-} ]]; then
  export __EGL_VENDOR_LIBRARY_FILENAMES=$nv
fi
export LD_LIBRARY_PATH="$UNPACKED/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
RESULTS=$(mktemp -d)
# Whatever ends the run (the script, its budget, a kill from outside), OUTDIR gets what there is.
collect() {
  for f in README.md table-5.2.json; do
    if [[ -f $RESULTS/$f ]]; then cp "$RESULTS/$f" "$DEST/"; fi
  done
  tar -C "$RESULTS" -czf "$DEST/gpu-bench.tar.gz" .
}
trap collect EXIT
trap 'exit 143' TERM INT
rc=0
# The log goes into the tarball too: a failure's reasons are printed, not written to a file.
GPU_BENCH_CLI="$UNPACKED/deepimage" "$ROOT/scripts/gpu-bench.sh" "$RESULTS" 2>&1 |
  tee "$RESULTS/gpu-bench.log" || rc=$?
exit $rc
RUN
chmod +x "$BUNDLE/run.sh"
du -sh "$BUNDLE" | awk '{print "gpu-bundle: " $2 " holds " $1}'
