#!/usr/bin/env bash
# Regenerates the sample bags in this folder (same seed, same decoded messages on the same installation).
#
#   bash bags/regenerate.sh [OUT_DIR]     (default: this folder; existing sample bags are replaced)
#
# MAKE_BAG picks the command (default: make_bag on PATH, else python3 -m seated_occupant.cli.make_bag);
# MAKE_BAG_ARGS are appended to every call (e.g. "--compression-level 1": same messages, faster, larger).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=${1:-$here}
if [ -n "${MAKE_BAG:-}" ]; then read -r -a make_bag <<<"$MAKE_BAG"
elif command -v make_bag >/dev/null 2>&1; then make_bag=(make_bag)
else make_bag=(python3 -m seated_occupant.cli.make_bag); fi
mkdir -p "$out"
read -r -a extra <<<"${MAKE_BAG_ARGS:-}"
run() { "${make_bag[@]}" "$out/$1" "${@:2}" --compression-level 19 --force --quiet "${extra[@]}"; }

# ISO 8608 class C road (geometric-mean Gd(n0) = 256e-6 m^3) at 20 m/s through the IRI Golden Car, 60 s, 200 Hz.
run road_class_c_20mps --signal road --class C --speed 20 --duration 60 --rate 200 --seed 1
# Band-limited random floor acceleration, 0.5-20 Hz, 1 m/s^2 r.m.s., 60 s at 200 Hz: for STH estimation.
run random_0p5_20hz --signal random --low-hz 0.5 --high-hz 20 --rms 1 --duration 60 --rate 200 --seed 2
# A drive at 100 Hz: 600 m of class A at 15 m/s, a 40 mm bump and a 30 mm pothole on 600 m of class C at 20 m/s
# (70 s), as a noisy, slightly tilted IMU reads it.
run drive_a_to_c_bumps --signal drive --segment 600:A:15 --segment 600:C:20 --bump 800:40:0.5 \
  --bump 1000:-30:0.8 --noise 0.02 --bias 0.01,-0.02,0.03 --tilt 1,-2 --rate 100 --seed 4
