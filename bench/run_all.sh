#!/usr/bin/env bash
# Runs every benchmark once and merges their JSON into bench/results/<date>.json.
#
#   bench/run_all.sh [--quick]
#
# triad_bench (1 and 2 threads), palabos_bench (650 x 650, one thread), coupled_bench
# (2000 grains on 650 x 650, ipc and tcp), dem_bench (the 2000-octagon ring, 1 and
# 2 threads, LIGGGHTS's sphere monolayer as the peer) and, when it
# is built, lbm_bench (650 x 650, 1 and 2 threads). Benchmarks are measurements,
# never pass/fail tests; the machine may be shared, so compare figures from one
# report only. BUILD_DIR (default: build) is the CMake build folder; it is
# configured with the benchmarks on if needed and only the benchmark targets are
# built. --quick runs fewer steps (a smoke test of the script).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build="${BUILD_DIR:-build}"
steps=500
[[ "${1:-}" == "--quick" ]] && steps=50

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DBDL_BUILD_BENCH=ON
fi
for t in triad_bench palabos_bench lbm_bench coupled_bench dem_bench; do
  cmake --build "$build" -j2 --target "$t" >/dev/null 2>&1 ||
    echo "run_all: target $t not built (not configured or failed), skipped" >&2
done

bin="$build/bin"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# run NAME COMMAND...: stdout (one JSON object) to $tmp/NAME.json, errors reported.
run() {
  local name="$1"
  shift
  if [[ ! -x "$1" ]]; then
    echo "run_all: $1 not built, $name skipped" >&2
    return 0
  fi
  echo "run_all: $name: $*" >&2
  if ! "$@" >"$tmp/$name.json" 2>"$tmp/$name.err"; then
    echo "run_all: $name failed:" >&2
    tail -n 5 "$tmp/$name.err" >&2
  fi
}

run triad_1t "$bin/triad_bench" --threads 1
run triad_2t "$bin/triad_bench" --threads 2
run palabos_650_1t "$bin/palabos_bench" --nx 650 --steps "$steps" --threads 1
run lbm_650_1t "$bin/lbm_bench" --nx 650 --threads 1
run lbm_650_2t "$bin/lbm_bench" --nx 650 --threads 2
run coupled_2000 "$bin/coupled_bench" --exchanges "$((steps / 5))"
run dem_2000_1t "$bin/dem_bench" --grains 2000 --threads 1 --cycles "$((steps * 40))"
run dem_2000_2t "$bin/dem_bench" --grains 2000 --threads 2 --cycles "$((steps * 40))"

mkdir -p bench/results
out="bench/results/$(date +%Y-%m-%dT%H%M%S).json"
python3 - "$tmp" "$out" <<'PY'
import json, os, platform, subprocess, sys, time
tmp, out = sys.argv[1], sys.argv[2]
def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()
def commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except Exception:
        return None
report = {
    "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    "commit": commit(),
    "cpu": cpu_model(),
    "cores": os.cpu_count(),
    "results": {},
}
for name in sorted(os.listdir(tmp)):
    if not name.endswith(".json"):
        continue
    key = name[:-5]
    text = open(os.path.join(tmp, name)).read()
    entry = None
    for line in reversed(text.splitlines()):  # the last line that is a JSON object
        try:
            entry = json.loads(line)
            break
        except ValueError:
            continue
    if not isinstance(entry, dict):
        err = open(os.path.join(tmp, key + ".err")).read().strip().splitlines()
        entry = {"error": err[-1] if err else "no JSON on standard output"}
    report["results"][key] = entry
with open(out, "w") as f:
    json.dump(report, f, indent=2)
    f.write("\n")
print(out)
PY
