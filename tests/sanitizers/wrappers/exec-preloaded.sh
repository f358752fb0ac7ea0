# SPDX-License-Identifier: LGPL-2.1-or-later
# Sourced by the wrappers of this folder (scripts/sanitize.sh puts it first on PATH):
# exec_preloaded TOOL ARGS... runs the real TOOL, the next one on PATH after this folder, with
# the ASan runtime ($SANITIZE_LIBASAN) preloaded: programs not built with ASan that load the
# ASan-built plugin or metas' library need it first in their library list. Only that process
# gets it: LD_PRELOAD is not left in the environment of the shell scripts around it.
real_tool() {
  self_dir=$(cd "$(dirname "$0")" && pwd -P)
  old_ifs=$IFS
  IFS=:
  for d in $PATH; do
    [ -n "$d" ] || continue
    [ "$(cd "$d" 2> /dev/null && pwd -P)" = "$self_dir" ] && continue
    if [ -x "$d/$1" ] && [ ! -d "$d/$1" ]; then
      IFS=$old_ifs
      echo "$d/$1"
      return 0
    fi
  done
  IFS=$old_ifs
  echo "sanitize: no $1 on PATH after $self_dir" >&2
  return 1
}

# libstdc++ right after the runtime: a C program (gst-launch-1.0, python3) loads it only with the
# plugin, after ASan has looked for the __cxa_throw it wraps, and the first C++ exception (OpenCV
# refusing a bad camera file) would abort in ASan's CHECK instead of reaching our catch.
preload_asan() {
  : "${SANITIZE_LIBASAN:?set by scripts/sanitize.sh}"
  LD_PRELOAD="$SANITIZE_LIBASAN${SANITIZE_LIBSTDCXX:+:$SANITIZE_LIBSTDCXX}${LD_PRELOAD:+:$LD_PRELOAD}"
  export LD_PRELOAD
}

exec_preloaded() {
  tool=$(real_tool "$1") || exit 127
  shift
  preload_asan
  exec "$tool" "$@"
}
