#!/usr/bin/env bash
# Installs the Debian packages tubetree builds, tests and benchmarks with.
# Idempotent: installs only what is missing.  Uses sudo when not root.
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config git
  libinsighttoolkit5-dev libvtk9-dev libgdcm-dev libgdcm-tools libosd-dev
  libcjson-dev libspng-dev zlib1g-dev
  dicom3tools dcmtk
  assimp-utils
  python3 python3-numpy groff-base
  clang-14 libclang-rt-14-dev valgrind
  snakemake slurm-wlm munge orthanc orthanc-dev curl iproute2
  libcgal-dev libgmp-dev libmpfr-dev
  libopenvdb-dev
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
$SUDO apt-get update -qq
# orthanc, munge and slurm-wlm are services: the tests start their own on loopback, so
# their packages must not start the system ones (a temporary policy-rc.d says so)
policy=/usr/sbin/policy-rc.d
own_policy=0
if [ ! -e $policy ]; then
  printf '#!/bin/sh\nexit 101\n' | $SUDO tee $policy >/dev/null && $SUDO chmod 755 $policy && own_policy=1
fi
status=0
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || status=$?
if [ $own_policy -eq 1 ]; then $SUDO rm -f $policy; fi
exit $status
