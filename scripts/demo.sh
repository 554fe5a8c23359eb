#!/usr/bin/env bash
# The one-command demo: sets up the venv (scripts/setup_env.sh), makes a road bag (ISO 8608 class C at
# 20 m/s through the IRI Golden Car, 60 s of 1 kHz IMU) or takes yours, starts the occupant node, replays
# the bag into it while recording the node's outputs, then prints a comfort summary, writes the plots and
# checks the live outputs against offline processing of the same bag.
#
#   usage: scripts/demo.sh [BAG [TOPIC]]     (default: a generated road bag; TOPIC default /imu)
#
# Everything goes to out/demo/ (OUT overrides): road_bag/ (the generated input), recorded/ (the node's
# outputs, rosbag2 MCAP), report/ (process: report.json, PNG plots, its own output bag, summary.txt).
# DURATION (s, default 60) sets the generated bag's length; VENV picks the venv. DDS stays on this host
# (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) in a ROS_DOMAIN_ID of its own unless you set one.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${VENV:-$repo/.venv}
out=${OUT:-$repo/out/demo}
duration=${DURATION:-60}
bag=${1:-}
topic=${2:-/imu}
bash "$repo/scripts/setup_env.sh" "$venv"

# shellcheck disable=SC1091
source "$venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
unset ROS_LOCALHOST_ONLY
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$(( $$ % 101 + 1 ))}
mkdir -p "$out"
echo "demo: output in $out; ROS_DOMAIN_ID=$ROS_DOMAIN_ID"

if [ -z "$bag" ]; then
  bag=$out/road_bag
  echo "demo: make_bag $bag --signal road --class C --speed 20 --duration $duration"
  make_bag "$bag" --signal road --class C --speed 20 --duration "$duration" --seed 1 --force
fi

# The node reads the IMU reliably with a deep queue, and keeps 20 s of its per-sample outputs for the
# recorder (the default keeps 1 s), so a process starved of CPU for a few seconds on a busy machine catches
# up instead of losing samples: reliable keep-last history drops what a slow reader has not taken in time.
node_log=$out/occupant_node.log
echo "demo: starting occupant_node (log: $node_log)"
deep_outputs=()
for t in /occupant/joint_states /occupant/head/accel /occupant/trunk/accel; do
  deep_outputs+=(-p "qos_overrides.$t.publisher.depth:=20000")
done
occupant_node --ros-args -r "imu:=$topic" \
  -p qos_overrides."$topic".subscription.reliability:=reliable \
  -p qos_overrides."$topic".subscription.depth:=20000 "${deep_outputs[@]}" >"$node_log" 2>&1 &
node_pid=$!
stop_node() {
  if kill -0 "$node_pid" 2>/dev/null; then
    kill -INT "$node_pid" 2>/dev/null || true
    wait "$node_pid" 2>/dev/null || true
  fi
}
trap stop_node EXIT

qos=$out/replay_qos.yaml
printf '%s:\n  reliability: reliable\n  depth: 20000\n' "$topic" >"$qos"
outputs=(/occupant/joint_states /occupant/head/accel /occupant/trunk/accel /occupant/sth/linear
         /occupant/markers /comfort/floor/rms /comfort/floor/running_rms /comfort/floor/mtvv
         /comfort/floor/vdv /comfort/floor/exposure /comfort/head/rms /comfort/head/mtvv /comfort/head/vdv
         /comfort/trunk/rms /comfort/trunk/vdv)
echo "demo: replay $bag into the node, recording its outputs into $out/recorded"
replay "$bag" --topics "$topic" --qos-profile-overrides-path "$qos" --wait-timeout 180 \
  --record "${outputs[@]}" --record-output "$out/recorded" --force
stop_node
trap - EXIT

echo
echo "demo: comfort summary (the same pipeline over the bag)"
comfort "$bag" --topic "$topic"
echo
echo "demo: plots and report, and the live outputs checked against offline processing"
process "$bag" --topic "$topic" --out "$out/report" --force --compare "$out/recorded"
echo
echo "demo: plots in $out/report/$(basename "$bag")/ (time_history.png, running_rms.png, sth.png, weighted_spectra.png)"
