#!/usr/bin/env bash
# Installs kdar's build and test dependencies from Debian 12 packages.
# Idempotent: packages already present are skipped, so a second run is a no-op.
# Called by the README's two commands and by .ci/run.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libvulkan-dev mesa-vulkan-drivers libvulkan-volk-dev vulkan-tools
  glslang-tools glslang-dev spirv-tools vulkan-validationlayers
  libembree-dev libopenexr-dev python3-imath libtbb-dev
  libgtest-dev libgmock-dev
  libcli11-dev libfmt-dev libglm-dev libtinyobjloader-dev libpng-dev zlib1g-dev
  nlohmann-json3-dev
  libosd-dev  # OpenSubdiv: the reference the loopsubdiv tests compare with
  colord-data  # the CIE 1931 observer and standard illuminants: spectra to RGB (host/scene/cie.h)
  libopenmpi-dev openmpi-bin  # mpirun renders (docs/scale-out.md) and the ctest label mpi
  clang libclang-rt-14-dev  # the fuzz step and the sanitized tree of .ci/run: clang and its libFuzzer/ASan/UBSan runtimes
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
