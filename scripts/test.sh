#!/usr/bin/env bash
# Quick start, command 2: installs, builds, and runs the whole test suite (every CTest test except
# the slow closed-loop runs labelled "scenario"; run those with: ctest --test-dir build -L scenario).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
ctest --test-dir "$here/build" --output-on-failure -j 2 -LE scenario
