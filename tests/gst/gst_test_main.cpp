// SPDX-License-Identifier: LGPL-2.1-or-later
// GoogleTest main for element tests: GStreamer is initialised once, before any test runs.
#include <gst/gst.h>
#include <gtest/gtest.h>

int main(int argc, char **argv)
{
  gst_init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int ret = RUN_ALL_TESTS();
  gst_deinit();
  return ret;
}
