#!/usr/bin/env bash
# Sets up the venv (scripts/setup_env.sh) and writes the model report: natural frequencies, mode shapes and
# the seat-to-head transmissibility of the 5-DOF occupant model, as text/JSON with PNG plots, into
# out/model_report (OUT overrides). Extra arguments go to model_report (`scripts/report.sh --help`).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${VENV:-$repo/.venv}
out=${OUT:-$repo/out/model_report}
bash "$repo/scripts/setup_env.sh" "$venv"

echo "report: $venv/bin/model_report --out $out $*"
"$venv/bin/model_report" --out "$out" "$@"
echo "report: written to $out"
