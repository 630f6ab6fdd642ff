#!/usr/bin/env bash
# Configures and builds rovernav in ./build (Release, -j2). Installs the Debian packages first.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install_deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$here/build" -j "${ROVER_BUILD_JOBS:-2}"
