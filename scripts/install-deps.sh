#!/usr/bin/env bash
# Installs Kolsky's build and test dependencies from Debian 12 packages, if any is missing.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libhdf5-dev libgmsh-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev
  libfreexl-dev libzip-dev libexpat1-dev libxlsxwriter-dev libcpp-httplib-dev
  chromium hdf5-tools ccache)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "kolsky: installing ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
