#!/bin/sh
# The README's closed-loop figures and tables, from the committed specs, in one go (about 6 min
# on the 2-core machine).  Figures go to docs/figures/<scenario>/, reports and printed tables to
# benchmarks/results/simulate_<scenario>.{json,txt}.
set -e
cd "$(dirname "$0")/.."
run() {
    spec=$1; scenario=$2; shift 2
    nfgen simulate "specs/$spec.yaml" --scenario "$scenario" --workers 2 "$@" \
        --json "benchmarks/results/simulate_$scenario.json" --plot "docs/figures/$scenario" \
        | tee "benchmarks/results/simulate_$scenario.txt"
}
mkdir -p docs/figures
run spatial figure-1
run spatial optical-axis-rotation
run buehler table-1
run puma560 table-2
