#!/usr/bin/env bash
# Runs a validation campaign and commits-ready copies its results into docs/validation/NAME/:
#   bash scripts/validate.sh workflows/table7_2.toml table7_2 [--workers N] [--recorded RESULTS_CSV ...]
# The campaign resumes where it stopped if its folder (odec-campaigns/...) survives. --recorded (given to both the
# run and the report) takes the runs whose folders are gone from an earlier results.csv of the same keys, for
# example the committed docs/validation/NAME/results.csv (read before the copy below replaces it). With --only, just
# those runs are run; the results and the report copied still cover every finished and recorded run. --output (a
# campaign folder other than the file's) is used by the run, the status, the report and the copy alike.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
campaign="$1"; name="$2"; shift 2
recorded=(); output=()
for ((i = 1; i <= $#; i++)); do
  if [[ "${!i}" == "--recorded" ]]; then
    for ((j = i + 1; j <= $#; j++)); do [[ "${!j}" == --* ]] && break; recorded+=("${!j}"); done
  elif [[ "${!i}" == "--output" ]]; then
    j=$((i + 1)); output=(--output "${!j}")
  elif [[ "${!i}" == --output=* ]]; then
    output=(--output "${!i#--output=}")
  fi
done
.venv/bin/odec campaign run "$campaign" "$@" || true   # the report below lists runs that did not finish
# results.csv over every finished run (a run with --only writes it for those runs alone)
.venv/bin/odec campaign status "$campaign" ${output[@]+"${output[@]}"} ${recorded[@]+--recorded "${recorded[@]}"} >/dev/null || true
.venv/bin/odec campaign report "$campaign" ${output[@]+"${output[@]}"} ${recorded[@]+--recorded "${recorded[@]}"}
if [[ ${#output[@]} -gt 0 ]]; then out="${output[1]}"; else
  out="$(.venv/bin/python -c 'import sys; from odec.campaigns.spec import load_campaign; print(load_campaign(sys.argv[1]).output)' "$campaign")"
fi
mkdir -p "docs/validation/$name"
cp "$out/results.csv" "docs/validation/$name/results.csv"
cp "$out"/report/* "docs/validation/$name/"
echo "copied $out/results.csv and $out/report/ into docs/validation/$name/"
