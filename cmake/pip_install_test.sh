#!/bin/sh
# CTest pip_install_venv: the README's `pip install .` route, offline, into
# a fresh venv (Debian's python3-venv; --system-site-packages for Debian's
# setuptools, wheel and numpy), reusing this CMake build through setup.py's
# ROBOHOP_BUILD_DIR (so only the up-to-date targets _robohop and
# robohop_opencv_io are checked, not rebuilt: a fresh build of the extension
# takes about 20 minutes on the 2-core VM). Then, outside the checkout,
# `import robohop` must come from the venv, and tiny calls run: write_image +
# read_image of a PNG, and read_image of a BMP through the OpenCV I/O
# plugin, which must be the copy in the installed package.
#   sh cmake/pip_install_test.sh SOURCE_DIR BUILD_DIR
# Exit 77 (a skip) only when python3-venv is absent.
set -u
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
py=/usr/bin/python3
fail() { echo "FAIL: $*"; exit 1; }
if ! $py -c "import ensurepip, venv" 2>/dev/null; then
  echo "SKIPPED: $py has no venv/ensurepip module (install python3-venv)"
  exit 77
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/robohop_pip_test.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
venv=$tmp/venv
$py -m venv --system-site-packages "$venv" > "$tmp/venv.log" 2>&1 ||
  { cat "$tmp/venv.log"; fail "$py -m venv $venv exited non-zero"; }
# setuptools builds in the checkout (build/pip and python/robohop.egg-info,
# both ignored by git).
start=$(date +%s)
ROBOHOP_BUILD_DIR=$build "$venv/bin/python" -m pip install --no-build-isolation --no-deps --no-index \
  --disable-pip-version-check "$src" > "$tmp/pip.log" 2>&1 ||
  { tail -n 60 "$tmp/pip.log"; fail "pip install --no-build-isolation --no-deps $src exited non-zero"; }
echo "pip install took $(( $(date +%s) - start )) s (reusing $build)"
cd "$tmp" || exit 1
"$venv/bin/python" - "$venv" <<'PY' || fail "the pip-installed package does not work"
import os, sys
venv = os.path.realpath(sys.argv[1])
import numpy as np
import robohop
where = os.path.realpath(robohop.__file__)
assert where.startswith(venv + os.sep), f"robohop imported from {where}, not from the venv {venv}"
img = np.zeros((8, 12, 3), np.uint8)
img[2:5, 3:9] = (10, 200, 30)
robohop.write_image("t.png", img)
back = robohop.read_image("t.png")
assert back.shape == img.shape and (back == img).all(), "write_image/read_image did not round-trip"
# A BMP is decoded by the OpenCV I/O plugin (PNG, JPEG, TIFF, WebP are not).
import struct
h, w = img.shape[:2]
rowlen = (w * 3 + 3) & ~3
pixels = b"".join(img[y].tobytes() + b"\0" * (rowlen - w * 3) for y in range(h - 1, -1, -1))
with open("t.bmp", "wb") as f:
    f.write(b"BM" + struct.pack("<IHHI", 54 + len(pixels), 0, 0, 54)
            + struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(pixels), 2835, 2835, 0, 0) + pixels)
bmp = robohop.read_image("t.bmp")
assert bmp.shape == img.shape and (bmp == img).all(), "read_image of a BMP did not give its pixels"
maps = [l.split()[-1] for l in open("/proc/self/maps") if "librobohop_opencv_io" in l]
assert maps, "no OpenCV I/O plugin mapped after reading a BMP"
assert all(os.path.realpath(m).startswith(venv + os.sep) for m in maps), f"plugin not from the venv: {set(maps)}"
print("pip-installed robohop", robohop.__version__, "from", where, "; plugin", maps[0])
PY
