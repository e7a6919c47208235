#!/bin/sh
# CTest install_prefix_runs: `cmake --install BUILD --prefix TMP`, then the
# installed binary runs from TMP: `robohop --help`, `robohop demo`,
# `robohop info` on the map the demo wrote, `robohop map` of BMP frames
# (decoded by the OpenCV I/O plugin, which must be loaded from
# TMP/lib/robohop, not from the build tree); the installed Python package
# imports from TMP.
#   sh cmake/install_test.sh BUILD_DIR
set -u
build=$(cd "$1" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/robohop_install_test.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" 2>&1 ||
  { cat "$tmp/install.log"; fail "cmake --install $build --prefix $prefix exited non-zero"; }
bin=$prefix/bin/robohop
[ -x "$bin" ] || fail "$bin was not installed"
plugin=$prefix/lib/robohop/librobohop_opencv_io.so
[ -f "$plugin" ] || fail "$plugin was not installed"

cd "$tmp" || exit 1
"$bin" --help > help.txt 2>&1 || { cat help.txt; fail "installed robohop --help exited non-zero"; }
grep -q "Usage" help.txt || { cat help.txt; fail "installed robohop --help printed no usage"; }

"$bin" demo -o "$tmp/demo" --frames 3 > demo.txt 2>&1 || { cat demo.txt; fail "installed robohop demo exited non-zero"; }
[ -f "$tmp/demo/plan.png" ] || { ls -R "$tmp/demo"; fail "robohop demo wrote no plan.png"; }
"$bin" info "$tmp/demo/demo.db" --json > info.json 2>&1 ||
  { cat info.json; fail "installed robohop info $tmp/demo/demo.db exited non-zero"; }
grep -q '"frames": *3' info.json || { cat info.json; fail "robohop info does not report the demo's 3 frames"; }

# BMP frames are decoded by the OpenCV I/O plugin (JPEG, PNG, TIFF and WebP
# are not): mapping them must load it from PREFIX/lib/robohop, not from the
# build tree the binary was built in.
mkdir bmp && /usr/bin/python3 - bmp <<'PY' || fail "could not write the BMP frames"
import struct, sys
w, h = 320, 180
row = (w * 3 + 3) & ~3
for i in range(3):
    data = bytearray()
    for y in range(h - 1, -1, -1):
        r = bytearray()
        for x in range(w):
            r += bytes((((x + 8 * i) // 40 * 70) % 256, (y // 30 * 90) % 256, ((x + y + 8 * i) // 50 * 50) % 256))
        data += r + b"\0" * (row - len(r))
    head = b"BM" + struct.pack("<IHHI", 54 + len(data), 0, 0, 54)
    head += struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(data), 2835, 2835, 0, 0)
    with open(f"{sys.argv[1]}/f{i}.bmp", "wb") as f:
        f.write(head + data)
PY
LD_DEBUG=files "$bin" map bmp -o bmp.db > map.txt 2> ld.txt ||
  { cat map.txt; grep -v "^ *[0-9]*:" ld.txt; fail "installed robohop map (BMP frames) exited non-zero"; }
grep -q "calling init: $plugin" ld.txt ||
  { grep "librobohop" ld.txt; fail "robohop map did not load the OpenCV I/O plugin from $plugin"; }
if grep "calling init: $build" ld.txt; then fail "the installed binary loaded a plugin from the build tree $build"; fi
grep -q "3 frames" map.txt || { cat map.txt; fail "robohop map of 3 BMP frames did not report 3 frames"; }

# The Python package, when this build has one.
if [ -f "$build/python/robohop/__init__.py" ]; then
  site=$(ls -d "$prefix"/lib/python3*/dist-packages 2>/dev/null | head -n 1)
  [ -n "$site" ] || fail "the Python package was not installed under $prefix/lib/python3*/dist-packages"
  PYTHONPATH=$site /usr/bin/python3 -c "
import robohop, sys
assert robohop.__file__.startswith('$site/'), robohop.__file__
print('python package from', robohop.__file__)" || fail "the installed Python package does not import from $site"
fi
echo "installed to $prefix: robohop --help, demo, info, map of BMP frames (plugin $plugin); all ran"
