#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs like a plugin: `meson install --destdir` into a temporary folder, then, from there
# only, gst-inspect-1.0 finds the five elements, pkg-config finds gstreamer-locomotion-1.0, and
# examples/loco-print.c builds against the installed headers and library and runs the chain on a
# small rendered scene (made by the installed locomotion-scene).
# Usage: test-install.sh BUILD_DIR SOURCE_DIR PREFIX LIBDIR DATADIR SCENE.json WORK_DIR
set -euo pipefail
build=$1 source=$2 prefix=$3 libdir=$4 datadir=$5 scene=$6 work=$7
fail() { echo "FAIL: $*"; exit 1; }

rm -rf "$work" && mkdir -p "$work"
dest="$work/destdir"
meson install -C "$build" --no-rebuild --quiet --destdir "$dest" > "$work/install.log" 2>&1 ||
  { cat "$work/install.log"; fail "meson install --destdir failed"; }
root="$dest$prefix"
case $libdir in /*) lib="$dest$libdir" ;; *) lib="$root/$libdir" ;; esac
case $datadir in /*) share="$dest$datadir" ;; *) share="$root/$datadir" ;; esac
plugins="$lib/gstreamer-1.0"
[ -f "$plugins/libgstlocomotion.so" ] || fail "no libgstlocomotion.so in $plugins"
[ -f "$share/gst-locomotion/locomotion-model.json" ] || fail "the default model is not installed"
ls "$share"/gst-locomotion/mocap/cmu/*.bvh > /dev/null || fail "the CMU clips are not installed"
if [ -f "$build/gst-libs/gst/locomotion/GstLocomotion-1.0.typelib" ]; then
  [ -f "$lib/girepository-1.0/GstLocomotion-1.0.typelib" ] || fail "the typelib is not installed"
  [ -f "$share/gir-1.0/GstLocomotion-1.0.gir" ] || fail "the GIR is not installed"
fi
echo "installed into $root"

# Only the installed plugin: not the build tree's (the test environment points there), a fresh
# registry, and GStreamer's own plugins from the system path (GST_PLUGIN_SYSTEM_PATH unset).
export GST_PLUGIN_PATH="$plugins"
export GST_REGISTRY="$work/registry.bin"
unset GST_PLUGIN_SYSTEM_PATH GST_PLUGIN_SYSTEM_PATH_1_0
# The installed library, not a build tree's: an install into $prefix would find it through
# ld.so's paths; one into a destdir needs telling.
export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export GST_DEBUG_NO_COLOR=1

gst-inspect-1.0 locomotion > "$work/inspect.txt" 2>&1 || { cat "$work/inspect.txt"; fail "gst-inspect-1.0 locomotion"; }
grep -q "Filename *$plugins/libgstlocomotion.so" "$work/inspect.txt" ||
  { cat "$work/inspect.txt"; fail "gst-inspect-1.0 did not load the installed plugin"; }
for e in bgsub humantrack motionflow locomotiondecode skeletonoverlay; do
  grep -qE "^ *$e: " "$work/inspect.txt" || { cat "$work/inspect.txt"; fail "$e is not in the installed plugin"; }
  gst-inspect-1.0 "$e" > "$work/inspect-$e.txt" 2>&1 || fail "gst-inspect-1.0 $e"
done
echo "gst-inspect-1.0 finds bgsub humantrack motionflow locomotiondecode skeletonoverlay in $plugins"

# pkg-config: the installed .pc. Installed into a destdir, its prefix is not where it lies:
# the copy that pkg-config reads has only its prefix= line moved into the destdir.
pcfile="$lib/pkgconfig/gstreamer-locomotion-1.0.pc"
[ -f "$pcfile" ] || fail "gstreamer-locomotion-1.0.pc is not installed"
grep -q "$build" "$pcfile" && fail "the installed .pc names the build tree"
grep -qx "prefix=$prefix" "$pcfile" || fail "the installed .pc's prefix is not $prefix"
mkdir -p "$work/pkgconfig"
sed "s|^prefix=.*|prefix=$root|" "$pcfile" > "$work/pkgconfig/gstreamer-locomotion-1.0.pc"
export PKG_CONFIG_PATH="$work/pkgconfig"
pc=pkg-config
$pc --exists gstreamer-locomotion-1.0 || fail "pkg-config does not find gstreamer-locomotion-1.0"
cflags=$($pc --cflags gstreamer-locomotion-1.0)
libs=$($pc --libs gstreamer-locomotion-1.0)
echo "pkg-config gstreamer-locomotion-1.0 $($pc --modversion gstreamer-locomotion-1.0): $cflags $libs"
grep -q -- "-I$root/include/gstreamer-1.0" <<< "$cflags" || fail "cflags do not name the installed headers"
grep -q -- "-L$lib " <<< "$libs " || fail "libs do not name the installed library"
[ -f "$root/include/gstreamer-1.0/gst/locomotion/locomotion.h" ] || fail "locomotion.h is not installed"

# The example, compiled from a copy outside the source tree: only the installed headers serve.
cp "$source/examples/loco-print.c" "$work/"
cc -o "$work/loco-print" "$work/loco-print.c" $($pc --cflags --libs gstreamer-locomotion-1.0 gstreamer-app-1.0) \
  > "$work/cc.log" 2>&1 || { cat "$work/cc.log"; fail "loco-print.c does not build against the install"; }
ldd "$work/loco-print" > "$work/ldd.txt"
grep -q "=> $lib/libgstlocomotion-1.0.so" "$work/ldd.txt" ||
  { cat "$work/ldd.txt"; fail "loco-print is not linked to the installed library"; }

# The scene's people: the clips installed with the plugin.
LOCOMOTION_MOCAP_PATH="$share/gst-locomotion/mocap" "$root/bin/locomotion-scene" render "$scene" -o "$work/scene" > /dev/null
# A plugin installed into a destdir does not find its model where its prefix says (nor in the
# build machine's source tree): it says so, and GST_LOCOMOTION_DATADIR points it there.
# (Unless this machine has an install at the prefix itself.)
case $datadir in /*) at_prefix="$datadir" ;; *) at_prefix="$prefix/$datadir" ;; esac
if [ ! -e "$at_prefix/gst-locomotion/locomotion-model.json" ]; then
  if "$work/loco-print" "$work/scene/video.avi" "$work/scene/camera.yml" > /dev/null 2> "$work/nomodel.err"; then
    fail "the staged plugin found a default model outside its install"
  fi
  grep -q "default locomotion model is missing" "$work/nomodel.err" ||
    { tail "$work/nomodel.err"; fail "no clear error for the missing model"; }
  echo "the staged plugin says its default model is missing until GST_LOCOMOTION_DATADIR is set"
fi
export GST_LOCOMOTION_DATADIR="$share/gst-locomotion"
"$work/loco-print" "$work/scene/video.avi" "$work/scene/camera.yml" > "$work/print.txt" 2> "$work/print.err" ||
  { tail "$work/print.err"; fail "loco-print failed"; }
frames=$(wc -l < "$work/scene/truth.jsonl")
grep -q "^$frames frames$" "$work/print.err" || { tail "$work/print.err"; fail "not every frame came out"; }
lines=$(wc -l < "$work/print.txt")
walks=$(grep -c ' walk ' "$work/print.txt" || true)
echo "installed loco-print: $lines person-frames over $frames frames, $walks walking"
[ "$lines" -ge "$frames" ] || fail "too few person-frames"
[ $((walks * 2)) -ge "$lines" ] || fail "fewer than half the person-frames walk"
# Python through the installed introspection data prints what the C example printed.
if [ -f "$lib/girepository-1.0/GstLocomotion-1.0.typelib" ]; then
  python=
  for p in python3 /usr/bin/python3; do
    if "$p" -c 'import gi' 2> /dev/null; then python=$p; break; fi
  done
  [ -n "$python" ] || fail "no python3 with the gi module (Debian: python3-gi)"
  GI_TYPELIB_PATH="$lib/girepository-1.0" "$python" "$source/examples/loco_print.py" \
    "$work/scene/video.avi" "$work/scene/camera.yml" > "$work/print-py.txt" 2> "$work/print-py.err" ||
    { tail "$work/print-py.err"; fail "loco_print.py failed on the installed typelib"; }
  cmp -s "$work/print.txt" "$work/print-py.txt" || fail "loco_print.py and loco-print differ"
  echo "installed GstLocomotion-1.0.typelib: loco_print.py prints the same $lines lines"
fi

# The install is a few hundred MB (debug builds): keep only the logs.
rm -rf "$dest"
echo "PASS"
