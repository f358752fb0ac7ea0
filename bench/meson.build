# SPDX-License-Identifier: LGPL-2.1-or-later
# Tracking accuracy against rendered ground truth (bench/track-bench.sh runs it on every scene).
if get_option('tests').allowed()
  executable('locomotion-track-bench', 'track-bench.cpp',
    include_directories : include_directories('../tests/gst'),
    link_with : gst_test_utils,
    dependencies : [gstcheck_dep, gstapp_dep, gstvideo_dep, gstlocomotion_meta_dep,
      locomotion_core_dep])
endif

# Motion templates: match() speed per person-frame, and the tuning experiment (--tune).
executable('locomotion-template-bench', 'template-bench.cpp',
  dependencies : [locomotion_core_dep])

# Decoding accuracy: one Markdown row per decoded file (bench/decode-bench.sh runs it).
executable('locomotion-decode-score', 'decode-score.cpp',
  dependencies : [locomotion_core_dep])

# Tracking and walk/stand accuracy on real footage with box truth (bench/real-bench.sh runs it).
executable('locomotion-real-score', 'real-score.cpp',
  dependencies : [locomotion_core_dep])

# Soak: an hour of looped video through the whole chain, resident memory every minute
# (bench/soak-bench.sh runs it).
executable('locomotion-soak', 'soak.cpp',
  dependencies : [gst_dep, gstapp_dep])

# Load: per-frame time of the whole chain on a crowd of 50 people (bench/crowd-bench.sh runs it).
executable('locomotion-crowd', 'crowd.cpp',
  dependencies : [gst_dep, gstlocomotion_meta_dep])
