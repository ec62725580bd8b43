#!/bin/bash
# Compares Google Benchmark binaries (e.g. build/bin/trace_bench of two commits) on a noisy
# machine: runs each binary in turn, ROUNDS times, so that a slow spell of the host falls on
# both, and prints every benchmark's fastest real time per binary (the least disturbed run).
#
#   scripts/compare_benchmarks.sh 'eager/avx512/' 3 /tmp/trace_bench.old build/bin/trace_bench
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 FILTER ROUNDS BINARY..." >&2
  exit 2
fi
filter=$1
rounds=$2
shift 2
for _ in $(seq "$rounds"); do
  for binary in "$@"; do
    "$binary" --benchmark_filter="$filter" --benchmark_format=csv 2>/dev/null |
      awk -F, -v bin="$binary" '$1 ~ /^"/ && $1 != "\"name\"" { print $1, bin, $3, $5 }'
  done
done | awk '{ key = $1 " " $2; if (!(key in best) || $3 < best[key]) best[key] = $3; unit[key] = $4 }
            END { for (key in best) print key, best[key], unit[key] }' | sort
