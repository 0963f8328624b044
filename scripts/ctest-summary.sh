#!/usr/bin/env bash
# make test's runner: ctest as before, then how many tests skipped and why (from ctest's JUnit
# report). With CI=true a skip for anything but missing hardware (an instruction set such as
# AVX2 or AVX-512, a GPU) fails the run: CI installs the data set, the dragon and oiiotool, so
# any other skip is a test that should have run and did not.
#   scripts/ctest-summary.sh BUILD_DIR [JOBS] [more ctest arguments]
# Exit status: ctest's when it failed; else 1 for a skip CI does not allow; else 0.
set -u
build=${1:?usage: scripts/ctest-summary.sh BUILD_DIR [JOBS] [ctest arguments]}
jobs=${2:-$(nproc)}
shift $(($# < 2 ? $# : 2))
# Skip reasons that only say what this machine lacks (matched ignoring case).
hardware=${DEEPIMAGE_HARDWARE_SKIPS:-'AVX2|AVX-?512|instruction set|GPU'}

build=$(cd "$build" && pwd) || exit 2
junit="$build/Testing/ctest-junit.xml"
rm -f "$junit"
(cd "$build" && ctest --output-on-failure -j"$jobs" --output-junit "$junit" "$@")
status=$?
if [[ ! -s $junit ]]; then
  echo "ctest-summary: ctest wrote no report ($junit)" >&2
  exit $((status ? status : 2))
fi

# One line per skipped test: its name, a tab, the reason GoogleTest printed after "Skipped".
skips=$(python3 - "$junit" <<'PY'
import sys
import xml.etree.ElementTree as ET

for case in ET.parse(sys.argv[1]).getroot().iter("testcase"):
    if case.find("skipped") is None or case.get("status") == "disabled":
        continue
    out = (case.findtext("system-out") or "").splitlines()
    reason = ""
    for i, line in enumerate(out):
        if line.rstrip().endswith(": Skipped"):
            reason = next((l.strip() for l in out[i + 1:] if l.strip()), "")
            break
    print(f"{case.get('name')}\t{reason or 'no reason given'}")
PY
) || {
  echo "ctest-summary: could not read $junit" >&2
  exit $((status ? status : 2))
}

count=0
[[ -n $skips ]] && count=$(printf '%s\n' "$skips" | wc -l)
echo
echo "$count tests skipped"
unexplained=0
if ((count)); then
  # Grouped by reason, each with how many and the first test that gave it.
  printf '%s\n' "$skips" | awk -F'\t' '{n[$2]++; if (!($2 in first)) first[$2] = $1}
    END {for (r in n) printf "  %3d  %s (e.g. %s)\n", n[r], r, first[r]}' | sort -k1,1nr
  unexplained=$(printf '%s\n' "$skips" | cut -f2 | grep -Eivc -- "$hardware")
fi
if ((status)); then exit "$status"; fi
if [[ ${CI:-} == true ]] && ((unexplained)); then
  echo "ctest-summary: $unexplained skipped for a reason other than missing hardware" \
    "($hardware): CI=true allows only those" >&2
  exit 1
fi
exit 0
