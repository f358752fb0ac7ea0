// SPDX-License-Identifier: LGPL-2.1-or-later
// Per-frame time of the whole chain on one video (bench/crowd-bench.sh runs it on a crowd):
//   filesrc ! avidemux ! jpegdec ! videoconvert ! bgsub ! humantrack ! motionflow
//   ! locomotiondecode ! skeletonoverlay ! fakesink
// default properties, locomotiondecode's JSON Lines on, one streaming thread (no queue), so that
// a frame's push through the chain is one call: pad probes on each element's sink pad stamp the
// moment a frame reaches it, and the next frame's arrival at jpegdec (the demuxer pushes it as
// soon as the chain has returned) ends its push. Per frame n (frames in order of arrival):
//   chain_ms   bgsub's sink pad (n) -> jpegdec's sink pad (n + 1), or the EOS at bgsub for the
//              last frame: everything the five elements did for the push of frame n (including
//              skeletonoverlay drawing the frame that locomotiondecode let out during it)
//   source_ms  jpegdec's sink pad (n) -> bgsub's sink pad (n): decoding and conversion
//   bgsub_ms, humantrack_ms, motionflow_ms: from its sink pad to the next element's
//   decode_ms  locomotiondecode's sink pad (n) -> the end of the push (with skeletonoverlay)
// each as wall time (KEY_ms) and as the process's CPU time (KEY_cpu_ms: all threads, the measure
// that a shared machine disturbs least; above the wall time where motionflow runs in parallel),
// and per frame leaving the chain (in order, so frame n): bgsub's blobs, humantrack's tracks by
// status, the decoded states, and the resident memory (VmRSS) then. One TSV row per frame, to
// TIMES.tsv. A watchdog ends the run as stalled if no frame enters or leaves the chain (and no EOS
// reaches bgsub) for STALL_S seconds (default 120). Usage: locomotion-crowd VIDEO CAMERA JSONL
// TIMES.tsv [STALL_S] Exit status: 0 at EOS, 1 on a pipeline error, 3 when stalled, 2 on usage.
#include "proc_status.hpp"

#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

namespace
{

using Clock = std::chrono::steady_clock;

using loco_bench::status_kb;

// Where a frame's push is stamped: the sink pad of each element, in chain order.
enum Stage { kDecoder, kBgsub, kHumantrack, kMotionflow, kDecode, kStages };
const char *const kStageElements[kStages] = {"dec", "bg", "ht", "mf", "ld"};

struct OutFrame {
  int blobs = 0, tentative = 0, confirmed = 0, lost = 0, states = 0;
  long rss_kb = -1;
};

struct Crowd {
  std::mutex lock;
  Clock::time_point start;
  // Per stage, per frame: seconds of wall time since start, and of the process's CPU time.
  std::vector<double> stamps[kStages], cpu_stamps[kStages];
  double eos_at_bgsub = -1, eos_at_sink = -1, eos_cpu_at_bgsub = -1;
  std::vector<OutFrame> out;
  Clock::time_point last_progress;

  double now() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
};

// CPU time of the whole process (every thread: motionflow measures the tracks in parallel).
double cpu_now()
{
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

struct StageProbe {
  Crowd *crowd;
  Stage stage;
};

GstPadProbeReturn on_stage(GstPad *, GstPadProbeInfo *info, gpointer data)
{
  StageProbe *p = static_cast<StageProbe *>(data);
  Crowd *c = p->crowd;
  const double t = c->now(), cpu = cpu_now();
  std::lock_guard<std::mutex> hold(c->lock);
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
    c->stamps[p->stage].push_back(t);
    c->cpu_stamps[p->stage].push_back(cpu);
    if (p->stage == kBgsub)
      c->last_progress = Clock::now();
  } else if (p->stage == kBgsub &&
             GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_EOS) {
    c->eos_at_bgsub = t;
    c->eos_cpu_at_bgsub = cpu;
    c->last_progress = Clock::now();
  }
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_out(GstPad *, GstPadProbeInfo *info, gpointer data)
{
  Crowd *c = static_cast<Crowd *>(data);
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
    if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_EOS) {
      std::lock_guard<std::mutex> hold(c->lock);
      c->eos_at_sink = c->now();
    }
    return GST_PAD_PROBE_OK;
  }
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  OutFrame f;
  if (const GstLocoMaskMeta *mask = gst_buffer_get_loco_mask_meta(buf))
    f.blobs = int(mask->n_blobs);
  if (const GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta(buf))
    for (guint i = 0; i < tracks->n_tracks; i++)
      switch (tracks->tracks[i].status) {
      case GST_LOCO_TRACK_TENTATIVE:
        f.tentative++;
        break;
      case GST_LOCO_TRACK_CONFIRMED:
        f.confirmed++;
        break;
      case GST_LOCO_TRACK_LOST:
        f.lost++;
        break;
      }
  if (const GstLocoStateMeta *states = gst_buffer_get_loco_state_meta(buf))
    f.states = int(states->n_states);
  f.rss_kb = status_kb("VmRSS");
  std::lock_guard<std::mutex> hold(c->lock);
  c->out.push_back(f);
  c->last_progress = Clock::now();
  return GST_PAD_PROBE_OK;
}

double stamp(const std::vector<double> &v, size_t i)
{
  return i < v.size() ? v[i] : -1;
}

} // namespace

int main(int argc, char **argv)
{
  gst_init(&argc, &argv);
  if (argc < 5 || argc > 6) {
    std::fprintf(stderr, "usage: %s VIDEO CAMERA JSONL TIMES.tsv [STALL_S]\n", argv[0]);
    return 2;
  }
  const double stall_s = argc == 6 ? std::atof(argv[5]) : 120.0;
  gchar *desc = g_strdup_printf(
      "filesrc location=\"%s\" ! avidemux ! jpegdec name=dec ! videoconvert ! bgsub name=bg ! "
      "humantrack name=ht camera=\"%s\" ! motionflow name=mf ! "
      "locomotiondecode name=ld json-location=\"%s\" ! skeletonoverlay ! "
      "fakesink name=sink sync=false",
      argv[1], argv[2], argv[3]);
  GError *error = nullptr;
  GstElement *pipeline = gst_parse_launch(desc, &error);
  g_free(desc);
  if (!pipeline || error) {
    std::fprintf(stderr, "crowd: cannot build the pipeline: %s\n", error ? error->message : "?");
    return 1;
  }
  Crowd crowd;
  StageProbe probes[kStages];
  for (int s = 0; s < kStages; ++s) {
    probes[s] = {&crowd, Stage(s)};
    GstElement *e = gst_bin_get_by_name(GST_BIN(pipeline), kStageElements[s]);
    GstPad *pad = gst_element_get_static_pad(e, "sink");
    gst_pad_add_probe(
        pad, GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        on_stage, &probes[s], nullptr);
    gst_object_unref(pad);
    gst_object_unref(e);
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
  GstPad *sink_pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(
      sink_pad, GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
      on_out, &crowd, nullptr);
  gst_object_unref(sink_pad);
  gst_object_unref(sink);

  crowd.start = crowd.last_progress = Clock::now();
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipeline);
  int status = 0;
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered(
        bus, GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (msg) {
      if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        GError *err = nullptr;
        gchar *dbg = nullptr;
        gst_message_parse_error(msg, &err, &dbg);
        std::fprintf(stderr, "crowd: error from %s: %s\n%s\n", GST_OBJECT_NAME(msg->src),
                     err->message, dbg ? dbg : "");
        g_clear_error(&err);
        g_free(dbg);
        status = 1;
      }
      gst_message_unref(msg);
      break;
    }
    std::lock_guard<std::mutex> hold(crowd.lock);
    const double idle = std::chrono::duration<double>(Clock::now() - crowd.last_progress).count();
    if (idle > stall_s) {
      std::fprintf(stderr, "crowd: STALLED: no frame went in or out for %.0f s (%zu in, %zu out)\n",
                   idle, crowd.stamps[kBgsub].size(), crowd.out.size());
      status = 3;
      break;
    }
  }
  const double total = crowd.now();
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipeline);

  FILE *f = std::fopen(argv[4], "w");
  if (!f) {
    std::fprintf(stderr, "crowd: cannot write %s\n", argv[4]);
    return 2;
  }
  // Each time twice: wall (ms) and the process's CPU time (cpu_ms).
  std::fprintf(f, "frame");
  for (const char *k : {"chain", "source", "bgsub", "humantrack", "motionflow", "decode"})
    std::fprintf(f, "\t%s_ms\t%s_cpu_ms", k, k);
  std::fprintf(f, "\tblobs\ttentative\tconfirmed\tlost\tstates\trss_kb\n");
  const size_t frames = crowd.stamps[kBgsub].size();
  for (size_t n = 0; n < frames; ++n) {
    std::fprintf(f, "%zu", n);
    double at[2][kStages + 1];
    for (int clock = 0; clock < 2; ++clock) {
      const std::vector<double> *v = clock == 0 ? crowd.stamps : crowd.cpu_stamps;
      for (int s = 0; s < kStages; ++s)
        at[clock][s] = stamp(v[s], n);
      // The end of frame n's push: the next frame reaching the decoder, else the EOS at bgsub.
      at[clock][kStages] = n + 1 < v[kDecoder].size()
                               ? v[kDecoder][n + 1]
                               : (clock == 0 ? crowd.eos_at_bgsub : crowd.eos_cpu_at_bgsub);
    }
    const int spans[6][2] = {{kBgsub, kStages},      {kDecoder, kBgsub},
                             {kBgsub, kHumantrack},  {kHumantrack, kMotionflow},
                             {kMotionflow, kDecode}, {kDecode, kStages}};
    for (const auto &span : spans)
      for (int clock = 0; clock < 2; ++clock) {
        const double a = at[clock][span[0]], b = at[clock][span[1]];
        std::fprintf(f, "\t%.3f", a >= 0 && b >= 0 ? (b - a) * 1e3 : -1.0);
      }
    const OutFrame o = n < crowd.out.size() ? crowd.out[n] : OutFrame{-1, -1, -1, -1, -1, -1};
    std::fprintf(f, "\t%d\t%d\t%d\t%d\t%d\t%ld\n", o.blobs, o.tentative, o.confirmed, o.lost,
                 o.states, o.rss_kb);
  }
  std::fprintf(f,
               "# frames_in=%zu frames_out=%zu wall_s=%.3f eos_flush_ms=%.3f vmhwm_kb=%ld "
               "status=%d\n",
               frames, crowd.out.size(), total,
               crowd.eos_at_sink >= 0 && crowd.eos_at_bgsub >= 0
                   ? (crowd.eos_at_sink - crowd.eos_at_bgsub) * 1e3
                   : -1.0,
               status_kb("VmHWM"), status);
  std::fclose(f);
  std::fprintf(stderr, "crowd: %zu frames in, %zu out in %.1f s, peak %.1f MB%s\n", frames,
               crowd.out.size(), total, status_kb("VmHWM") / 1024.0,
               status == 0 ? "" : (status == 3 ? " (stalled)" : " (error)"));
  return status;
}
