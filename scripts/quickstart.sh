#!/usr/bin/env bash
# Quick start, command 1: installs, builds, and runs the main job — a multi-mode traversal of the
# default mixed scene with the onboard image classifier — and writes a report on it. Also builds
# the scene's rasters, preview and statistics. Prints where everything is.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
out="${1:-$here/out/quickstart}"
rover="$here/build/tools/rover"
mkdir -p "$out"
"$rover" terrain build mixed --out "$out/mixed"
"$rover" terrain preview "$out/mixed" --out "$out/mixed_preview.png"
"$rover" terrain stats "$out/mixed" --json > "$out/mixed_stats.json"
# exit 1 means the experiment ran and failed (a hazard, no path, ...): still a complete record
status=0
"$rover" traverse mixed --mode multi --classifier image --seed 1 --out "$out/runs/mixed/multi-image/seed-1" || status=$?
if [ "$status" -gt 1 ]; then exit "$status"; fi
"$rover" report "$out/runs" --out "$out/report"
echo
echo "scene rasters:  $out/mixed/"
echo "preview:        $out/mixed_preview.png"
echo "statistics:     $out/mixed_stats.json"
echo "traversal:      $out/runs/mixed/multi-image/seed-1/ (metrics.json, trajectory.csv, events.jsonl, map.png)"
echo "report:         $out/report/report.md"
