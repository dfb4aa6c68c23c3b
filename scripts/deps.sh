#!/usr/bin/env bash
# Installs the Debian packages perchland builds with, when any is missing.
set -euo pipefail
pkgs=(build-essential cmake libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev
      libgtest-dev libgmock-dev libbenchmark-dev libyaml-cpp-dev nlohmann-json3-dev
      libsuitesparse-dev python3-matplotlib python3-dev pybind11-dev python3-numpy
      python3-pytest python3-distributed parallel clang libfuzzer-14-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "perchland: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
