#!/usr/bin/env bash
# Prints the opendbc message/signal counts fixture (tests/data/dbc/opendbc_counts.txt) with awk.
set -euo pipefail
dir=${1:-"$(dirname "$0")/../../../../shared/data/opendbc"}
cd "$dir"
find . -name '*.dbc' | sort | while read -r f; do
  awk -v f="${f#./}" 'BEGIN { m = 0; s = 0; p = 0 }
    /^[ \t]*BO_ / { if ($3 ~ /^VECTOR__INDEPENDENT_SIG_MSG/) p = 1; else { p = 0; m++ } }
    /^[ \t]+SG_ / { if (!p) s++ }
    END { print f, m, s }' "$f"
done
