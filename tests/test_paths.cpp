// Locations of shared test data and scratch folders for the test executables.
#include "test_paths.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace vcalib::test {

std::string sharedDataDir() {
  const char* env = std::getenv("VCALIB_SHARED_DATA");
  const std::filesystem::path p = env ? env : VCALIB_SHARED_DATA;
  std::error_code ec;
  return std::filesystem::is_directory(p, ec) ? p.string() : std::string();
}

std::string scratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path p = std::filesystem::path(VCALIB_BINARY_DIR) / "test-scratch" /
                            (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace vcalib::test
