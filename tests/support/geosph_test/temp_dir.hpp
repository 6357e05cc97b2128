#pragma once
// A fresh directory per test (named after the test, plus a random suffix so parallel ctest runs
// never share one), removed when the test ends.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace geosph_test {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            (std::string("geosph_") + info->test_suite_name() + "_" + info->name() + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace geosph_test
