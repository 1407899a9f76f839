#pragma once
// Shared test helpers: Eigen comparison with a tolerance, and test-data paths.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace povscan::test {

/// Succeeds if |a - b|_inf <= tol, printing both on failure.
template <typename A, typename B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a,
                                           const Eigen::MatrixBase<B>& b,
                                           double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch";
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |a - b| = " << err << " > " << tol << "\na =\n"
                                       << a << "\nb =\n"
                                       << b;
}

/// The repository root.
inline std::filesystem::path SourceDir() { return POVSCAN_SOURCE_DIR; }

/// A fresh, empty temporary folder for one test.
inline std::filesystem::path TempDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("povscan_test_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace povscan::test
