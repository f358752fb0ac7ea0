# Element tests (GstHarness)
