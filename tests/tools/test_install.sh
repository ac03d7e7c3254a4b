#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then a consumer project (tests/consumer)
# configured with find_package(msfam) against it, built and run; the installed binary
# runs and finds its installed GSD writer.
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -u
build="$1"; src="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cmake --install "$build" --prefix "$dir/prefix" >"$dir/install.log" 2>&1 \
  || { echo "FAIL cmake --install"; cat "$dir/install.log"; exit 1; }
for f in lib/cmake/msfam/msfamConfig.cmake lib/cmake/msfam/msfamConfigVersion.cmake \
         include/msfam/sim/potential.hpp include/msfam/io/h5.hpp bin/msfam share/msfam/export_gsd.py; do
  [ -e "$dir/prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
cmake -S "$src/tests/consumer" -B "$dir/consumer" -DCMAKE_PREFIX_PATH="$dir/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$dir/configure.log" 2>&1 \
  || { echo "FAIL consumer configure"; cat "$dir/configure.log"; exit 1; }
cmake --build "$dir/consumer" >"$dir/build.log" 2>&1 || { echo "FAIL consumer build"; cat "$dir/build.log"; exit 1; }
"$dir/consumer/consumer" || { echo "FAIL consumer run"; exit 1; }
echo "ok   consumer built with find_package(msfam) and ran"
# find_package with an incompatible version must fail.
mkdir -p "$dir/v2" && cat >"$dir/v2/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.20)
project(v2 LANGUAGES CXX)
find_package(msfam 9.0 REQUIRED)
CM
if cmake -S "$dir/v2" -B "$dir/v2/b" -DCMAKE_PREFIX_PATH="$dir/prefix" >/dev/null 2>&1; then
  echo "FAIL: find_package(msfam 9.0) succeeded"; exit 1; fi
echo "ok   find_package(msfam 9.0) refused by msfamConfigVersion.cmake"
m="$dir/prefix/bin/msfam"
"$m" enumerate --n 4 --trials 20 --seed 1 --threads 1 -o "$dir/c.h5" >/dev/null 2>&1 || { echo "FAIL installed enumerate"; exit 1; }
env -u MSFAM_EXPORT_GSD "$m" export --catalog "$dir/c.h5" --index 0 --format gsd -o "$dir/s.gsd" 2>"$dir/err" \
  || { echo "FAIL installed export gsd: $(cat "$dir/err")"; exit 1; }
echo "ok   installed binary: enumerate, export --format gsd (share/msfam/export_gsd.py)"
# msfam draw from the prefix: share/msfam/draw_packing.py with the installed readers
# (share/msfam/python/msfam), run from outside the source tree.
for f in share/msfam/draw_packing.py share/msfam/python/msfam/__init__.py; do
  [ -e "$dir/prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
(cd "$dir" && env -u MSFAM_DRAW_PACKING "$m" draw --catalog "$dir/c.h5" --index 0 -o "$dir/s.png" 2>"$dir/err") \
  && [ "$(head -c 4 "$dir/s.png" | tail -c 3)" = PNG ] || { echo "FAIL installed draw: $(cat "$dir/err")"; exit 1; }
echo "ok   installed binary: draw (share/msfam/draw_packing.py, share/msfam/python/msfam)"
# The bindings, when built, are installed beside the readers and import from there.
if [ -e "$build/python/msfam/__init__.py" ] && ls "$build"/python/msfam/_core*.so >/dev/null 2>&1; then
  (cd "$dir" && PYTHONPATH="$dir/prefix/share/msfam/python" /usr/bin/python3 -c \
    'import msfam, sys; assert msfam.core.available, "no _core"; assert msfam.__file__.startswith(sys.argv[1]), msfam.__file__' \
    "$dir/prefix") || { echo "FAIL installed msfam._core"; exit 1; }
  echo "ok   installed msfam._core imports from share/msfam/python"
fi
