#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Tracking accuracy on every benchmark scene (bench/scenes/*.json): MOTA, IDF1, ID switches,
# misses, false positives, median ground/speed/height errors and the chain's frames per second.
# Usage: bench/track-bench.sh [BUILD_DIR] [OUT_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-scenes"}
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
exec "$build/bench/locomotion-track-bench" "$out" "$here"/scenes/*.json
