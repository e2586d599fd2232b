#!/usr/bin/env bash
# Build softinduct_msgs (a plain ament_cmake interface package) against the ROS 2 prefix that the
# PyPI wheels install into $VIRTUAL_ENV, and install it into that same prefix.
#
# The wheels' exported CMake targets carry include paths of the wheel build host; the fix lives
# here (tools/cmake/wheel_include_fix.cmake, injected with CMAKE_PROJECT_INCLUDE), never in
# softinduct_msgs/CMakeLists.txt, which stays buildable by colcon on a normal ROS 2 install.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)
: "${VIRTUAL_ENV:?VIRTUAL_ENV must name the venv to build into}"
PY="$VIRTUAL_ENV/bin/python"
BUILD="$ROOT/.build/softinduct_msgs"
LOG="$ROOT/.build/softinduct_msgs.log"

mkdir -p "$ROOT/.build"
touch "$ROOT/.build/COLCON_IGNORE"
rm -rf "$BUILD"
mkdir -p "$BUILD"

PY_INCLUDES="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])');$("$PY" -c 'import numpy; print(numpy.get_include())')"

{
  AMENT_PREFIX_PATH="$VIRTUAL_ENV" CMAKE_PREFIX_PATH="$VIRTUAL_ENV" cmake -S "$ROOT/softinduct_msgs" -B "$BUILD" \
    -DCMAKE_INSTALL_PREFIX="$VIRTUAL_ENV" \
    -DCMAKE_BUILD_TYPE=Release \
    -DBUILD_TESTING=OFF \
    -DPython3_EXECUTABLE="$PY" \
    -DCMAKE_PROJECT_INCLUDE="$ROOT/tools/cmake/wheel_include_fix.cmake" \
    "-DSOFTINDUCT_PYTHON_INCLUDE_DIRS=$PY_INCLUDES"
  cmake --build "$BUILD" --parallel 2
  cmake --install "$BUILD"
} > "$LOG" 2>&1 || { tail -n 30 "$LOG" >&2; exit 1; }

"$PY" -c 'import softinduct_msgs.msg' || { echo "softinduct_msgs was built but does not import" >&2; exit 1; }
