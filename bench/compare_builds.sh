#!/usr/bin/env bash
# Runs the controller, building and DARE benchmarks of two build trees of the
# same source alternately (A, B, A, B), 5 repetitions each, and prints the
# medians, tagged A1, B1, A2, B2. How docs/benchmarks.md compares -O2 with -O3:
#   cmake -S . -B /tmp/o2 -G Ninja -DCMAKE_BUILD_TYPE=Release \
#         "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" -DADASTAB_BUILD_TESTS=OFF \
#         -DADASTAB_BUILD_EXAMPLES=OFF -DADASTAB_BUILD_BENCHMARKS=ON
#   ninja -C /tmp/o2 adastab_bench bench_riccati bench_building20
#   bench/compare_builds.sh build/release /tmp/o2
# Run it on an idle machine; the figures of one run are only comparable with
# each other.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 <build-dir-A> <build-dir-B>" >&2; exit 2; }
src=$(cd "$(dirname "$0")/.." && pwd)
reps=(--benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
run() {
  local dir=$1/bench tag=$2
  "$dir/adastab_bench" "${reps[@]}" \
    --benchmark_filter='^(ArLqrInfinite/Structured/(60/20/9|9/1/3)|ArLqrFinite/Structured/9/1/3/300)$' |
    grep median | sed "s/^/$tag /"
  (cd "$src" && "$dir/bench_building20" "${reps[@]}" \
    --benchmark_filter='^Building20/(KalmanStep|LqgUpdate|ArLqrInfiniteOnEstimate)$' | grep median | sed "s/^/$tag /")
  "$dir/bench_riccati" "${reps[@]}" --benchmark_filter='^BM_Dare/n:(12/m:1|69/m:20)/checks:1$' |
    grep median | sed "s/^/$tag /"
}
uptime
run "$1" A1
run "$2" B1
run "$1" A2
run "$2" B2
uptime
