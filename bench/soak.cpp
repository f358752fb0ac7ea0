// SPDX-License-Identifier: LGPL-2.1-or-later
// Soak run of the whole chain (bench/soak-bench.sh runs it): loops one video into one continuous
// stream of MINUTES minutes of stream time and runs it, as fast as it goes, through
//   appsrc ! videoconvert ! bgsub ! humantrack ! motionflow ! locomotiondecode ! skeletonoverlay
//   ! fakesink
// with default properties and locomotiondecode's JSON Lines output on. Every minute of stream
// time (counted at the sink) and every minute of wall time it writes a row to SAMPLES.tsv: the
// process's resident memory (VmRSS of /proc/self/status), frames out, wall and stream seconds,
// the size of the JSON Lines file.
//
// The looped video is decoded by a second pipeline (filesrc ! decodebin ! appsink) that seeks
// back to the start at each end; its frames are pushed into the chain's appsrc with timestamps
// n / FRAMERATE, so the chain sees one stream whose timestamps and frame numbers only increase.
// Usage: locomotion-soak VIDEO CAMERA FRAMERATE MINUTES JSONL SAMPLES.tsv [WALL_SAMPLE_S]
//   FRAMERATE  the true capture rate, N/D (e.g. 7/1 for vtest.avi); it is also humantrack's
//   WALL_SAMPLE_S  seconds between wall-time samples (default 60)
// Exit status: 0 when the chain reached EOS after every frame, 1 on a pipeline error, 2 on usage.
#include "proc_status.hpp"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

namespace
{

using Clock = std::chrono::steady_clock;

using loco_bench::status_kb;

long long file_bytes(const std::string &path)
{
  struct stat st;
  return stat(path.c_str(), &st) == 0 ? (long long)st.st_size : -1;
}

struct Soak {
  std::string jsonl;
  FILE *samples = nullptr;
  std::mutex lock; // the samples file, written by the streaming and the sampling threads
  Clock::time_point start;
  int fps_n = 0, fps_d = 1;
  guint64 frames_per_minute = 0;
  std::atomic<guint64> frames_out{0};
  std::atomic<bool> done{false};
  GMutex wait_lock;
  GCond wait_cond;

  void sample(const char *kind)
  {
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const guint64 out = frames_out.load();
    const double stream = double(out) * fps_d / fps_n;
    const long rss = status_kb("VmRSS");
    const long long bytes = file_bytes(jsonl);
    std::lock_guard<std::mutex> hold(lock);
    std::fprintf(samples, "%s\t%.3f\t%.3f\t%" G_GUINT64_FORMAT "\t%ld\t%lld\n", kind, wall, stream,
                 out, rss, bytes);
    std::fflush(samples);
    std::fprintf(stderr,
                 "soak: %-6s wall %7.1f s  stream %7.1f s (%5.1f min)  %8" G_GUINT64_FORMAT
                 " frames  %7.1f MB  x%.2f real time  JSONL %.1f MB\n",
                 kind, wall, stream, stream / 60, out, rss / 1024.0, wall > 0 ? stream / wall : 0,
                 bytes / 1048576.0);
  }
};

// Counts the frames that leave the chain; a row every minute of stream time.
GstPadProbeReturn on_frame_out(GstPad *, GstPadProbeInfo *, gpointer data)
{
  Soak *soak = static_cast<Soak *>(data);
  const guint64 n = ++soak->frames_out;
  if (n % soak->frames_per_minute == 0)
    soak->sample("stream");
  return GST_PAD_PROBE_OK;
}

// A row every WALL_SAMPLE_S seconds of wall time, until the run ends.
struct Sampler {
  Soak *soak;
  gint64 period_us;
};

gpointer run_sampler(gpointer data)
{
  Sampler *s = static_cast<Sampler *>(data);
  gint64 next = g_get_monotonic_time() + s->period_us;
  g_mutex_lock(&s->soak->wait_lock);
  while (!s->soak->done.load()) {
    if (!g_cond_wait_until(&s->soak->wait_cond, &s->soak->wait_lock, next)) {
      g_mutex_unlock(&s->soak->wait_lock);
      s->soak->sample("wall");
      g_mutex_lock(&s->soak->wait_lock);
      next += s->period_us;
    }
  }
  g_mutex_unlock(&s->soak->wait_lock);
  return nullptr;
}

// An error anywhere in the chain ends the appsrc's stream, so that a push blocked on its full
// queue (the chain's streaming thread stopped) returns instead of waiting for ever.
GstBusSyncReply on_chain_message(GstBus *, GstMessage *msg, gpointer in)
{
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR)
    gst_app_src_end_of_stream(GST_APP_SRC(in));
  return GST_BUS_PASS;
}

// The first error message on a bus, or nullptr.
GstMessage *pop_error(GstBus *bus, GstClockTime timeout)
{
  return gst_bus_timed_pop_filtered(bus, timeout, GST_MESSAGE_ERROR);
}

void print_error(const char *who, GstMessage *msg)
{
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(msg, &err, &dbg);
  std::fprintf(stderr, "soak: %s error from %s: %s\n%s\n", who, GST_OBJECT_NAME(msg->src),
               err->message, dbg ? dbg : "");
  g_clear_error(&err);
  g_free(dbg);
}

} // namespace

int main(int argc, char **argv)
{
  gst_init(&argc, &argv);
  if (argc < 7 || argc > 8) {
    std::fprintf(stderr,
                 "usage: %s VIDEO CAMERA FRAMERATE MINUTES JSONL SAMPLES.tsv [WALL_SAMPLE_S]\n",
                 argv[0]);
    return 2;
  }
  const char *video = argv[1], *camera = argv[2];
  Soak soak;
  if (std::sscanf(argv[3], "%d/%d", &soak.fps_n, &soak.fps_d) != 2 || soak.fps_n <= 0 ||
      soak.fps_d <= 0) {
    std::fprintf(stderr, "soak: FRAMERATE must be N/D, e.g. 7/1, not %s\n", argv[3]);
    return 2;
  }
  const double minutes = std::atof(argv[4]);
  const double wall_period = argc == 8 ? std::atof(argv[7]) : 60.0;
  if (minutes <= 0 || wall_period <= 0) {
    std::fprintf(stderr, "soak: MINUTES and WALL_SAMPLE_S must be positive\n");
    return 2;
  }
  soak.jsonl = argv[5];
  soak.frames_per_minute =
      std::max<guint64>(1, gst_util_uint64_scale_round(60, soak.fps_n, soak.fps_d));
  const guint64 total = guint64(minutes * 60.0 * soak.fps_n / soak.fps_d + 0.5);
  soak.samples = std::fopen(argv[6], "w");
  if (!soak.samples) {
    std::fprintf(stderr, "soak: cannot write %s\n", argv[6]);
    return 2;
  }
  std::fprintf(soak.samples, "kind\twall_s\tstream_s\tframes\trss_kb\tjsonl_bytes\n");

  GError *error = nullptr;
  gchar *src_desc = g_strdup_printf("filesrc location=\"%s\" ! decodebin ! appsink name=out "
                                    "sync=false max-buffers=2",
                                    video);
  GstElement *source = gst_parse_launch(src_desc, &error);
  g_free(src_desc);
  if (!source || error) {
    std::fprintf(stderr, "soak: cannot build the source: %s\n", error ? error->message : "?");
    return 1;
  }
  gchar *chain_desc = g_strdup_printf(
      "appsrc name=in format=time block=true max-bytes=0 max-buffers=2 ! videoconvert ! bgsub ! "
      "humantrack camera=\"%s\" framerate=%d/%d ! motionflow ! "
      "locomotiondecode json-location=\"%s\" ! skeletonoverlay ! fakesink name=sink sync=false",
      camera, soak.fps_n, soak.fps_d, soak.jsonl.c_str());
  GstElement *chain = gst_parse_launch(chain_desc, &error);
  g_free(chain_desc);
  if (!chain || error) {
    std::fprintf(stderr, "soak: cannot build the chain: %s\n", error ? error->message : "?");
    return 1;
  }
  GstAppSink *out = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(source), "out"));
  GstAppSrc *in = GST_APP_SRC(gst_bin_get_by_name(GST_BIN(chain), "in"));
  GstElement *sink = gst_bin_get_by_name(GST_BIN(chain), "sink");
  GstPad *sink_pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, on_frame_out, &soak, nullptr);
  gst_object_unref(sink_pad);
  GstBus *source_bus = gst_element_get_bus(source);
  GstBus *chain_bus = gst_element_get_bus(chain);
  gst_bus_set_sync_handler(chain_bus, on_chain_message, in, nullptr);

  gst_element_set_state(source, GST_STATE_PLAYING);
  gst_element_set_state(chain, GST_STATE_PLAYING);
  g_mutex_init(&soak.wait_lock);
  g_cond_init(&soak.wait_cond);
  soak.start = Clock::now();
  Sampler sampler{&soak, gint64(wall_period * 1e6)};
  GThread *sampler_thread = g_thread_new("soak-sampler", run_sampler, &sampler);
  soak.sample("start");

  int status = 0;
  guint64 pushed = 0, loops = 0, loop_frames = 0;
  bool caps_set = false;
  GstMessage *msg = nullptr;
  while (pushed < total) {
    // Waits in steps, so that an error of the source (which brings no EOS) is seen.
    GstSample *sample = gst_app_sink_try_pull_sample(out, 100 * GST_MSECOND);
    if ((msg = pop_error(source_bus, 0))) {
      print_error("source", msg);
      status = 1;
      if (sample)
        gst_sample_unref(sample);
      break;
    }
    if (!sample && !gst_app_sink_is_eos(out))
      continue;
    if (!sample) {
      // The end of the video: back to its start, the stream goes on.
      if (loop_frames == 0) {
        std::fprintf(stderr, "soak: the video gave no frame\n");
        status = 1;
        break;
      }
      ++loops;
      loop_frames = 0;
      if (!gst_element_seek_simple(source, GST_FORMAT_TIME,
                                   GstSeekFlags(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE), 0)) {
        std::fprintf(stderr, "soak: seeking the video back to its start failed\n");
        status = 1;
        break;
      }
      continue;
    }
    if (!caps_set) {
      GstCaps *caps = gst_caps_copy(gst_sample_get_caps(sample));
      gst_caps_set_simple(caps, "framerate", GST_TYPE_FRACTION, soak.fps_n, soak.fps_d, nullptr);
      gst_app_src_set_caps(in, caps);
      gst_caps_unref(caps);
      caps_set = true;
    }
    // A new buffer on the same memory, stamped as the next frame of the one stream.
    GstBuffer *buf = gst_buffer_copy(gst_sample_get_buffer(sample));
    gst_sample_unref(sample);
    GST_BUFFER_PTS(buf) = gst_util_uint64_scale(pushed, GST_SECOND * soak.fps_d, soak.fps_n);
    GST_BUFFER_DTS(buf) = GST_BUFFER_PTS(buf);
    GST_BUFFER_DURATION(buf) =
        gst_util_uint64_scale(pushed + 1, GST_SECOND * soak.fps_d, soak.fps_n) -
        GST_BUFFER_PTS(buf);
    GST_BUFFER_OFFSET(buf) = pushed;
    GST_BUFFER_OFFSET_END(buf) = pushed + 1;
    if (gst_app_src_push_buffer(in, buf) != GST_FLOW_OK) {
      if ((msg = pop_error(chain_bus, GST_SECOND)))
        print_error("chain", msg);
      else
        std::fprintf(stderr, "soak: the chain refused frame %" G_GUINT64_FORMAT "\n", pushed);
      status = 1;
      break;
    }
    ++pushed;
    ++loop_frames;
    if ((msg = pop_error(chain_bus, 0))) {
      print_error("chain", msg);
      status = 1;
      break;
    }
  }
  if (msg)
    gst_message_unref(msg);
  if (status == 0) {
    gst_app_src_end_of_stream(in);
    msg = gst_bus_timed_pop_filtered(chain_bus, GST_CLOCK_TIME_NONE,
                                     GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
      print_error("chain", msg);
      status = 1;
    }
    gst_message_unref(msg);
  }
  soak.sample("end");
  g_mutex_lock(&soak.wait_lock);
  soak.done = true;
  g_cond_signal(&soak.wait_cond);
  g_mutex_unlock(&soak.wait_lock);
  g_thread_join(sampler_thread);

  const double wall = std::chrono::duration<double>(Clock::now() - soak.start).count();
  const guint64 frames = soak.frames_out.load();
  const double stream = double(frames) * soak.fps_d / soak.fps_n;
  std::fprintf(soak.samples,
               "# pushed=%" G_GUINT64_FORMAT " frames_out=%" G_GUINT64_FORMAT
               " loops=%" G_GUINT64_FORMAT " loop_frames=%" G_GUINT64_FORMAT
               " wall_s=%.3f stream_s=%.3f vmhwm_kb=%ld status=%d\n",
               pushed, frames, loops + (loop_frames > 0), loop_frames, wall, stream,
               status_kb("VmHWM"), status);
  std::fclose(soak.samples);
  std::fprintf(
      stderr,
      "soak: %" G_GUINT64_FORMAT " frames in, %" G_GUINT64_FORMAT
      " out (%.1f min of stream) in %.1f s: %.1f frames/s, x%.2f real time; peak %.1f MB\n",
      pushed, frames, stream / 60, wall, frames / wall, stream / wall, status_kb("VmHWM") / 1024.0);
  gst_element_set_state(chain, GST_STATE_NULL);
  gst_element_set_state(source, GST_STATE_NULL);
  gst_object_unref(source_bus);
  gst_object_unref(chain_bus);
  gst_object_unref(out);
  gst_object_unref(in);
  gst_object_unref(sink);
  gst_object_unref(chain);
  gst_object_unref(source);
  return status;
}
