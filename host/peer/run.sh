#!/bin/bash
# Benchmark peer (not part of the product): leapcast's software renderer against VTK's
# vtkFixedPointVolumeRayCastMapper, see docs/peer.md. Extra arguments go to vtk_peer.py
# (e.g. --sizes 512 --rounds 7). LEAPCAST_BUILD picks the build folder (default build-lead).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(realpath -m "${LEAPCAST_BUILD:-$repo/build-lead}")  # absolute: the scenes it writes name files by it

# Debian's VTK lives in /usr/bin/python3's dist-packages; `python3` on PATH may be another
# interpreter (a pyenv shim here) that cannot import it.
py=/usr/bin/python3
need=()
for pkg in python3-vtk9 python3-numpy xvfb xauth; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "run.sh: installing ${need[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need[@]}"
fi

# LEAPCAST_NO_BUILD=1 measures the binary as it is (e.g. while the tree is mid-edit).
[ "${LEAPCAST_NO_BUILD:-0}" = 1 ] || cmake --build "$build" -j2 --target leapcast

# VTK's render window needs an X display even off screen; the ray casting itself is on the CPU,
# Mesa's software GL only draws the finished image.
exec xvfb-run -a -s "-screen 0 1280x1024x24" "$py" "$repo/host/peer/vtk_peer.py" \
  --leapcast "$build/host/app/leapcast" --work "$build/peer" --out "$build/peer/out" "$@"
