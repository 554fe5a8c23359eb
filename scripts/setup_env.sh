#!/usr/bin/env bash
# Sets up (or refreshes) the development venv of seated_occupant and prints what it did.
#
#   usage: scripts/setup_env.sh [VENV]        (default: .venv in the repository)
#
# 1. ROS 2 Jazzy in the venv: ../shared/tools/ros2cli/install.sh VENV (rclpy and message wheels from PyPI,
#    colcon with colcon-ros, the real `ros2` CLI). Where that script is missing, a plain venv gets the
#    rclpy wheels and colcon from PyPI only; without the ros2 CLI the `ros2 run` tests then skip, saying why.
# 2. The node's message packages not in the installer (visualization_msgs, rosgraph_msgs).
# 3. `pip install -e .[test,fleet]`: the package (numpy, scipy, numba, pyyaml, ruamel.yaml, matplotlib,
#    rosbags, mcap) plus pytest, sympy, ruff, mypy, roadprofile and playwright, and the fleet extra (dask,
#    distributed, pyarrow).
# 4. The browser of the HTML report tests: Debian's chromium and fonts-dejavu-core with apt-get, only when
#    run as root and /usr/bin/chromium is missing. Playwright drives that browser and never downloads its
#    own. When apt-get fails (no root, no network) the set-up says so and goes on; those tests then skip,
#    saying why.
#
# Idempotent: a stamp in the venv holds a hash of everything the set-up depends on; when it matches and
# the package imports, the script returns at once. PYTHON picks the interpreter for a new venv (python3).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${1:-$repo/.venv}
mkdir -p "$venv"
venv=$(cd "$venv" && pwd)
python=${PYTHON:-python3}
ros_installer="$repo/../shared/tools/ros2cli/install.sh"
stamp="$venv/.seated_occupant_setup"

export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1

# One set-up at a time per venv (test.sh and report.sh may start together).
if command -v flock >/dev/null 2>&1; then
  exec 9>"$venv/.seated_occupant_setup.lock"
  flock 9
fi

hash_inputs() {
  echo "repo=$repo"
  "$python" --version 2>&1
  cat "$repo/setup.py" "$repo/setup.cfg" "$repo/package.xml" "${BASH_SOURCE[0]}"
  if [ -f "$ros_installer" ]; then cat "$ros_installer"; else echo "no ros2cli installer"; fi
}
want=$(hash_inputs | sha256sum | cut -d' ' -f1)

if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x "$venv/bin/python" ] \
   && "$venv/bin/python" -c "import seated_occupant" >/dev/null 2>&1; then
  echo "setup_env: $venv is up to date (stamp matches setup.py, setup.cfg, package.xml and the installers)"
  exit 0
fi

start=$SECONDS
if [ ! -x "$venv/bin/python" ]; then
  echo "setup_env: creating venv $venv with $("$python" --version 2>&1)"
  "$python" -m venv "$venv"
fi

if [ -f "$ros_installer" ]; then
  echo "setup_env: installing ROS 2 Jazzy (rclpy, colcon, ros2 CLI) with $ros_installer"
  bash "$ros_installer" "$venv"
else
  echo "setup_env: $ros_installer not found (../shared is not beside this clone);"
  echo "setup_env: falling back to rclpy wheels and colcon from PyPI. The ros2 CLI is not on PyPI, so the"
  echo "setup_env: 'ros2 run' tests will skip; a system Jazzy (source /opt/ros/jazzy/setup.bash) also works."
  "$venv/bin/python" -m pip install -q \
    "ros-jazzy-rclpy[fastrtps]" ros-jazzy-std-msgs ros-jazzy-sensor-msgs ros-jazzy-geometry-msgs \
    ros-jazzy-diagnostic-msgs ros-jazzy-std-srvs ros-jazzy-ament-package catkin-pkg colcon-common-extensions
fi

# Message packages the live node needs beyond the installer's set (std_srvs comes with it; these do not):
# MarkerArray for the posture markers, rosgraph_msgs for /clock under use_sim_time.
echo "setup_env: installing the node's message packages (visualization_msgs, rosgraph_msgs, std_srvs)"
"$venv/bin/python" -m pip install -q ros-jazzy-visualization-msgs ros-jazzy-rosgraph-msgs ros-jazzy-std-srvs

echo "setup_env: pip install -e '${repo}[test,fleet]' (seated_occupant, pytest, sympy, playwright, dask, distributed, pyarrow)"
"$venv/bin/python" -m pip install -q -e "${repo}[test,fleet]"

# The HTML report tests drive /usr/bin/chromium; the fonts package matters because chromium-common only
# recommends fonts, and a browser without any draws no text.
missing=()
[ -x /usr/bin/chromium ] || missing+=(chromium)
dpkg-query -W -f='${Status}' fonts-dejavu-core 2>/dev/null | grep -q "ok installed" || missing+=(fonts-dejavu-core)
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup_env: browser for the HTML report tests: /usr/bin/chromium and fonts-dejavu-core are there"
elif [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
  echo "setup_env: ${missing[*]} missing and this is not root with apt-get: the browser tests may skip"
  echo "setup_env: (as root: apt-get install chromium fonts-dejavu-core)"
else
  echo "setup_env: installing ${missing[*]} with apt-get (the HTML report tests' browser)"
  if ! { DEBIAN_FRONTEND=noninteractive apt-get update -q \
         && DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"; } \
       >"$venv/.seated_occupant_apt.log" 2>&1; then
    echo "setup_env: apt-get could not install ${missing[*]} (see $venv/.seated_occupant_apt.log); going on,"
    echo "setup_env: the browser tests will skip where no browser is usable"
  fi
fi

echo "$want" >"$stamp"
echo "setup_env: done in $((SECONDS - start)) s; activate with: source $venv/bin/activate"
