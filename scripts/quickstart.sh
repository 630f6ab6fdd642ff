#!/usr/bin/env bash
# Quick start, command 1: installs, builds, and runs the main job.
# Until the closed loop lands, the main job builds the default mixed scene and writes its preview
# and statistics; it prints where they are.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
out="${1:-$here/out/quickstart}"
rover="$here/build/tools/rover"
"$rover" terrain build mixed --out "$out/mixed"
"$rover" terrain preview "$out/mixed" --out "$out/mixed_preview.png"
"$rover" terrain stats "$out/mixed" --json > "$out/mixed_stats.json"
"$rover" terrain stats "$out/mixed"
echo
echo "scene rasters:  $out/mixed/"
echo "preview:        $out/mixed_preview.png"
echo "statistics:     $out/mixed_stats.json"
