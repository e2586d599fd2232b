#!/usr/bin/env bash
# colcon build of both packages (softinduct_msgs, softinduct_ros) on the venv underlay made by
# `make setup` — the same layout `ros2 run` resolves: install/softinduct_ros/lib/softinduct_ros/<exe>.
# The repo root is itself a package, so colcon does not look below it: softinduct_msgs is named too.
# On a machine with a ROS 2 distribution installed, use plain `colcon build` instead (README).
#
# Usage: tools/colcon_build.sh [WORKDIR] [extra colcon build args...]   (WORKDIR default: .)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(realpath -m "${1:-.}"); shift || true
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
[ -x "$PY" ] || { echo "colcon_build: no .venv; run 'make setup' first" >&2; exit 1; }

PY_INCLUDES="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])');$("$PY" -c 'import numpy; print(numpy.get_include())')"
mkdir -p "$WORK"
export PATH="$VENV/bin:$PATH" VIRTUAL_ENV="$VENV" AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
exec "$VENV/bin/colcon" --log-base "$WORK/log" build \
  --base-paths "$ROOT" "$ROOT/softinduct_msgs" \
  --build-base "$WORK/build" --install-base "$WORK/install" \
  --event-handlers console_cohesion- status- summary+ \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$PY" \
    -DCMAKE_PROJECT_INCLUDE="$ROOT/tools/cmake/wheel_include_fix.cmake" \
    "-DSOFTINDUCT_PYTHON_INCLUDE_DIRS=$PY_INCLUDES" \
  "$@"
