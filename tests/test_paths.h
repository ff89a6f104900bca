// Locations of shared test data and scratch folders for the test executables.
#pragma once

#include <string>

namespace vcalib::test {

/// ../shared/data, or "" when it is absent (tests that need it GTEST_SKIP with a message).
std::string sharedDataDir();
/// A fresh, empty scratch folder under the build tree, unique to the calling test.
std::string scratchDir();

}  // namespace vcalib::test

/// Skips the current test when ../shared/data is absent.
#define VCALIB_REQUIRE_SHARED_DATA()                                                    \
  do {                                                                                  \
    if (::vcalib::test::sharedDataDir().empty())                                        \
      GTEST_SKIP() << "../shared/data is absent: skipping a test that needs real data"; \
  } while (0)
