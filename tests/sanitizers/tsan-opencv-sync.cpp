// SPDX-License-Identifier: LGPL-2.1-or-later
// cv::parallel_for_ as ThreadSanitizer sees it, for scripts/tsan.sh (in the same preloaded library
// as tsan-glib-sync.c). Debian's OpenCV runs the stripes on TBB's workers, whose hand-over is not
// visible to TSan (TBB is not built with it): what the caller wrote before the loop and what the
// stripes wrote for it to read after would all look like races. This wrapper of the exported
// cv::parallel_for_ (which every cv::parallel_for_ with a lambda calls) tells TSan what the call
// guarantees: everything before it happens before every stripe, every stripe before everything
// after it. Stripes stay unordered among themselves, so a race between two stripes (two parts of
// one loop writing the same thing) is still reported.
#include <opencv2/core/utility.hpp>

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>

extern "C" void __tsan_acquire(void *addr);
extern "C" void __tsan_release(void *addr);

namespace
{

using ParallelFor = void (*)(const cv::Range &, const cv::ParallelLoopBody &, double);

// The stripes of one call: each starts after the call's start and ends before its end.
class AnnotatedBody : public cv::ParallelLoopBody
{
public:
  AnnotatedBody(const cv::ParallelLoopBody &body, char *fork, char *join)
      : body_(body), fork_(fork), join_(join)
  {
  }
  void operator()(const cv::Range &range) const override
  {
    __tsan_acquire(fork_);
    body_(range);
    __tsan_release(join_);
  }

private:
  const cv::ParallelLoopBody &body_;
  char *fork_, *join_;
};

} // namespace

namespace cv
{

void parallel_for_(const Range &range, const ParallelLoopBody &body, double nstripes)
{
  static const ParallelFor real = [] {
    void *f = dlsym(RTLD_NEXT, "_ZN2cv13parallel_for_ERKNS_5RangeERKNS_16ParallelLoopBodyEd");
    if (!f) {
      std::fprintf(stderr, "tsan-opencv-sync: no cv::parallel_for_ after this library\n");
      std::abort();
    }
    return reinterpret_cast<ParallelFor>(f);
  }();
  char tokens[2];
  __tsan_release(&tokens[0]);
  real(range, AnnotatedBody(body, &tokens[0], &tokens[1]), nstripes);
  __tsan_acquire(&tokens[1]);
}

} // namespace cv
