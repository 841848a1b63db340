#!/usr/bin/env bash
# Installs the Debian packages rowtrace needs to build, test and benchmark.
# Idempotent: prints nothing and touches nothing when every package is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config help2man
  libembree-dev libtbb-dev
  openmpi-bin libopenmpi-dev
  libpng-dev zlib1g-dev libopenexr-dev libzstd-dev
  nlohmann-json3-dev libtinyobjloader-dev libcli11-dev libstb-dev
  libgtest-dev libbenchmark-dev
  iproute2 python3
)
# Extra groups on request: `install-deps.sh bench` adds plotting, `fuzz` adds clang,
# `slurm` a Slurm for tests/slurm.sh, `format` clang-format, `corpus` the OBJ files of
# assimp's tests for tests/obj_corpus.sh, `tachyon` Tachyon and its example scenes for
# tests/tachyon_examples.sh, `video` the ffmpeg binary that `-o NAME.mp4`
# pipes an animation's frames to, `loaded` stress-ng for `make test-loaded`.
for group in "$@"; do
  case "$group" in
    bench) packages+=(python3 python3-matplotlib dpkg-dev) ;;
    fuzz) packages+=(clang libclang-rt-dev) ;;
    peers) packages+=(tachyon tachyon-bin-nox libtachyon-mt-0 povray hyperfine time python3) ;;
    slurm) packages+=(slurm-wlm munge) ;;
    format) packages+=(clang-format) ;;
    corpus) packages+=(assimp-testmodels) ;;
    tachyon) packages+=(tachyon-bin-nox tachyon-doc) ;;
    video) packages+=(ffmpeg) ;;
    loaded) packages+=(stress-ng) ;;
    *) echo "install-deps.sh: unknown group '$group' (known: bench, fuzz, peers, slurm, format, corpus, tachyon, video, loaded)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
((${#missing[@]} == 0)) && exit 0

echo "install-deps.sh: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo=sudo
fi
export DEBIAN_FRONTEND=noninteractive
# A fresh machine has no package lists yet; refresh once if the install cannot find a package.
if ! $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >/tmp/rowtrace-apt.log 2>&1; then
  $sudo apt-get update -q >>/tmp/rowtrace-apt.log 2>&1
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >>/tmp/rowtrace-apt.log 2>&1 || {
    echo "install-deps.sh: apt-get failed; see /tmp/rowtrace-apt.log" >&2; tail -5 /tmp/rowtrace-apt.log >&2; exit 1; }
fi
