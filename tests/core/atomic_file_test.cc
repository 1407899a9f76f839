#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The folder's entries other than `keep`.
int OthersIn(const fs::path& dir, const std::string& keep) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename() != keep;
  return n;
}

TEST(AtomicFileTest, ReplacesTheFileAndLeavesNoTwin) {
  const fs::path dir = test::TempDir("atomic_file");
  WriteFileAtomically(dir / "a.txt", "old");
  WriteFileAtomically(dir / "a.txt", std::string("new\0bytes", 9));
  EXPECT_EQ(Read(dir / "a.txt"), std::string("new\0bytes", 9));
  EXPECT_EQ(OthersIn(dir, "a.txt"), 0);
}

TEST(AtomicFileTest, NothingAppearsBeforeCloseAndAnAbandonedFileKeepsTheOld) {
  const fs::path dir = test::TempDir("atomic_file_staged");
  WriteFileAtomically(dir / "b.csv", "v1\n");
  {
    StagedFile f(dir / "b.csv");
    f.Write("v2,");
    const int n = 7;
    f.Write(&n, sizeof n);
    EXPECT_EQ(Read(dir / "b.csv"), "v1\n");  // still the old one
    ASSERT_EQ(OthersIn(dir, "b.csv"), 1);    // the twin
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename() != "b.csv") EXPECT_TRUE(IsTemporaryName(e.path().filename()));
  }  // abandoned
  EXPECT_EQ(Read(dir / "b.csv"), "v1\n");
  EXPECT_EQ(OthersIn(dir, "b.csv"), 0);
  StagedFile g(dir / "b.csv");
  g.Write("v3");
  g.Close();
  EXPECT_EQ(Read(dir / "b.csv"), "v3");
  EXPECT_NE(test::ErrorOf([&] { g.Write("x"); }).find("already closed"), std::string::npos);
  EXPECT_FALSE(IsTemporaryName("b.csv"));
}

TEST(AtomicFileTest, AFileThatCannotBeWrittenIsNamed) {
  const fs::path dir = test::TempDir("atomic_file_missing");
  const fs::path f = dir / "no_such_folder" / "c.json";
  EXPECT_NE(
      test::ErrorOf([&] { WriteFileAtomically(f, "{}"); }).find(f.string() + ": cannot write"),
      std::string::npos);
}

}  // namespace
}  // namespace povscan
