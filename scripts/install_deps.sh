#!/usr/bin/env bash
# Installs every Debian 12 package rovernav needs to build, test and run. Idempotent: packages that
# are already present are skipped, and apt-get is not touched at all when nothing is missing.
# Works as root; uses sudo otherwise.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libbullet-dev            # physics (sim/)
  libeigen3-dev            # linear algebra (everywhere)
  liboctomap-dev           # obstacle map (perception/)
  libopencv-dev            # image features + cv::ml classifier, PNG/JPEG I/O (perception/, tools/)
  libosmesa6-dev           # offscreen OpenGL camera (sim/)
  libcurl4-openssl-dev     # VLM client (perception/)
  nlohmann-json3-dev       # JSON configs and reports
  doctest-dev              # tests
  libgdal-dev              # DEM and PDS3 import (tools/terrain import, classify --image)
  libcpp-httplib-dev       # loopback VLM server in tests
)

if [ "$(id -u)" -eq 0 ]; then SUDO=(); else SUDO=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
