#!/usr/bin/env bash
# Builds the fuzz targets (clang, AddressSanitizer, libFuzzer) in their own build directory and
# runs each for a number of executions. See docs/fuzzing.md.
#
#   tests/fuzz/run.sh                    every target, 10^6 executions each
#   tests/fuzz/run.sh --smoke            every target, 2000 executions each, from the seeds only (CI)
#   tests/fuzz/run.sh --runs N [-j J] [TARGET...]
#
# Targets: study robot mesh-stl mesh-obj mesh-ply mesh-off. -j runs J targets at once (default 1).
# The build directory is build/fuzz (STEWIE_FUZZ_BUILD_DIR): never the default GCC build.
# Exit status: 0 when every target ran its executions with no finding, 1 otherwise.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${STEWIE_FUZZ_BUILD_DIR:-$root/build/fuzz}"
lock=/tmp/stewie-build.lock  # the machine's build lock: one build at a time

all_targets=(study robot mesh-stl mesh-obj mesh-ply mesh-off)
runs=1000000
smoke=0
jobs=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=1; runs=2000 ;;
    --runs) runs="$2"; shift ;;
    -j) jobs="$2"; shift ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}"; exit 0 ;;
    study|robot|mesh-stl|mesh-obj|mesh-ply|mesh-off) targets+=("$1") ;;
    *) echo "run.sh: unknown argument '$1' (targets: ${all_targets[*]})" >&2; exit 2 ;;
  esac
  shift
done
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")

# clang and its libFuzzer runtime: installed when missing (./stewie installs everything else).
packages=(clang-14 libclang-rt-14-dev cmake ninja-build)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "run.sh: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}" >&2
fi

locked() { flock "$lock" "$@"; }

# Configure once: only the libraries the targets link are ever built, each instrumented.
t_build=$(date +%s)
mkdir -p "$build"
if [ ! -f "$build/build.ninja" ]; then
  flags="-fsanitize=address,fuzzer-no-link -fno-omit-frame-pointer -gline-tables-only"
  locked cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" -DCMAKE_C_FLAGS_RELEASE=-O1 -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
    > "$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
fi
if ! locked nice -n 10 cmake --build "$build" --target fuzz_targets -j "$(nproc)" > "$build/build.log" 2>&1; then
  cat "$build/build.log" >&2
  echo "run.sh: the fuzz build failed (log: $build/build.log)" >&2
  exit 1
fi
echo "fuzz build: $(( $(date +%s) - t_build )) s (log: $build/build.log)"

# ASan: a small quarantine (the default 256 MB one makes every run touch fresh pages) and short
# allocation stacks; leaks are findings (libFuzzer checks them). libFuzzer: a run taking over
# 20 s is a hang, one allocating over 1 GB at once or holding over 2 GB is a finding.
export ASAN_OPTIONS="${ASAN_OPTIONS:-quarantine_size_mb=16:malloc_context_size=10:max_malloc_fill_size=0:detect_leaks=1}"
# assimp's own leaks on malformed files are suppressed (lsan.supp): they are reported once, in
# docs/fuzzing.md, and they grow the process (hence the larger RSS limit of the mesh targets).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/lsan.supp:print_suppressions=0}"
fuzz_flags=(-timeout=20 -malloc_limit_mb=1024 -print_final_stats=1)

binary_of() { case "$1" in mesh-*) echo "$build/fuzz_mesh" ;; *) echo "$build/fuzz_$1" ;; esac; }
seeds_of() {
  case "$1" in
    study) ls "$root"/studies/examples/*.yaml "$root"/studies/templates/study.yaml ;;
    robot) ls "$root"/studies/robots/*.yaml "$root"/studies/templates/robot.yaml ;;
    mesh-*) ls "$here/seeds/${1#mesh-}"/* ;;
  esac
}

# One target: its corpus (the seeds; for a long run, also what earlier long runs found, kept in
# build/fuzz/corpus/), N executions, findings written to build/fuzz/findings/TARGET/.
run_target() {
  local t="$1" corpus log
  log="$build/logs/$t.log"
  if [ $smoke -eq 1 ]; then corpus="$build/smoke-corpus/$t"; rm -rf "$corpus"; else corpus="$build/corpus/$t"; fi
  mkdir -p "$corpus" "$build/findings/$t" "$build/logs"
  seeds_of "$t" | while read -r f; do cp -n "$f" "$corpus/" || true; done
  local ext=""
  case "$t" in mesh-*) ext=".${t#mesh-}" ;; esac
  local start rc=0
  start=$(date +%s)
  local rss=2048
  [ -n "$ext" ] && rss=4096
  STEWIE_FUZZ_MESH_EXT="$ext" nice -n 10 "$(binary_of "$t")" "${fuzz_flags[@]}" -rss_limit_mb=$rss -runs="$runs" \
    $([ $smoke -eq 1 ] && echo -seed=1) -artifact_prefix="$build/findings/$t/" "$corpus" > "$log" 2>&1 || rc=$?
  local executed corpus_size findings
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corpus_size=$(ls "$corpus" | wc -l)
  findings=$(ls "$build/findings/$t" | wc -l)
  printf '%-9s %9s executions in %5d s, corpus %5d, exit %d, findings %d%s\n' "$t" "${executed:-?}" \
    $(( $(date +%s) - start )) "$corpus_size" "$rc" "$findings" \
    "$([ "$rc" -ne 0 ] && echo " (log: $log)")"
  if [ "$rc" -ne 0 ]; then grep -E "^==[0-9]+==ERROR|^SUMMARY|Test unit written|uncaught|deadly|timeout|out-of-memory|leak" "$log" | head -8 | sed 's/^/    /'; fi
  return "$rc"
}

echo "fuzzing ${targets[*]}: $runs executions each"
t_all=$(date +%s)
passed=0
failed=0
pids=()
tally() { if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); fi; }
for t in "${targets[@]}"; do
  if [ "$jobs" -le 1 ]; then
    tally run_target "$t"
  else
    run_target "$t" &
    pids+=($!)
    if [ ${#pids[@]} -ge "$jobs" ]; then tally wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  fi
done
for p in "${pids[@]+"${pids[@]}"}"; do tally wait "$p"; done
echo "fuzzing: $(( $(date +%s) - t_all )) s, $([ $failed -eq 0 ] && echo "no findings" || echo "FINDINGS (see above)")"
echo "fuzz: $passed passed, $failed failed"
[ $failed -eq 0 ]
