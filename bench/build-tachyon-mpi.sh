#!/usr/bin/env bash
# Builds Tachyon's own MPI binary from Debian's source package: upstream's
# `make linux-mpi-thr` (MPI between processes, POSIX threads within), with the optimising
# flags of upstream's linux-64-thr target, which that MPI target leaves out (it builds at
# -O0). Adds a deb-src entry for Debian's archive where none is configured. Prints the
# binary's path; reuses a binary built before.
# Usage: bench/build-tachyon-mpi.sh DIR
set -euo pipefail
dir=$(realpath -m "${1:?usage: bench/build-tachyon-mpi.sh DIR}")
bin=$dir/tachyon-mpi/compile/linux-mpi-thr/tachyon
[[ -x $bin ]] && { echo "$bin"; exit 0; }
command -v mpicc >/dev/null || { echo "build-tachyon-mpi.sh: no mpicc (apt-get install libopenmpi-dev)" >&2; exit 2; }
if ! grep -rqsE '^(Types: *deb-src|deb-src )' /etc/apt/sources.list /etc/apt/sources.list.d/; then
  echo "build-tachyon-mpi.sh: adding a deb-src entry for Debian's archive" >&2
  cat >/etc/apt/sources.list.d/rowtrace-debian-src.sources <<SRC
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $(. /etc/os-release && echo "$VERSION_CODENAME")
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  apt-get update -qq >&2
fi
mkdir -p "$dir/src"
cd "$dir/src"
# The upstream tarball is what is built; Debian's own patches (its debian.tar.xz) are not
# needed for the MPI target, and the archive does not always still hold them.
apt-get source --download-only tachyon >&2 || true
orig=$(ls tachyon_*.orig.tar.* 2>/dev/null | head -1)
[[ -n $orig ]] || { echo "build-tachyon-mpi.sh: apt-get source tachyon fetched no upstream tarball" >&2; exit 1; }
rm -rf "$dir/tachyon-mpi" "$dir/unpack"
mkdir "$dir/unpack"
tar xf "$orig" -C "$dir/unpack"
mv "$dir/unpack"/* "$dir/tachyon-mpi"
rmdir "$dir/unpack"
make -C "$dir/tachyon-mpi/unix" linux-mpi-thr "MISCFLAGS=-O3 -fomit-frame-pointer -ffast-math" >"$dir/build.log" 2>&1 ||
  { echo "build-tachyon-mpi.sh: make linux-mpi-thr failed (log: $dir/build.log)" >&2; exit 1; }
echo "$bin"
