// The batch list reader (io/batch_list.h): paths relative to the list's folder, comments and
// blank lines skipped, CR line ends and trailing spaces ignored, bad lines located.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "io/batch_list.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

class ListFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "anisofit-list-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const fs::path p = dir_ / "m.list";
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(ListFile, PathsCommentsAndLineEnds) {
  const std::string list =
      write("# materials\nm0.csv\r\n\n  # not a comment.csv\nsub/m1.alta  \n/abs/x.binary");
  const std::vector<fs::path> paths = read_batch_list(list);
  ASSERT_EQ(paths.size(), 4u);
  EXPECT_EQ(paths[0], dir_ / "m0.csv");
  EXPECT_EQ(paths[1], dir_ / "  # not a comment.csv")
      << "only a '#' in the first column is a comment";
  EXPECT_EQ(paths[2], dir_ / "sub/m1.alta");
  EXPECT_EQ(paths[3], fs::path("/abs/x.binary"));
}

TEST_F(ListFile, BadLinesAreLocated) {
  try {
    read_batch_list(write("a.csv\n\nb\0c.csv\n"s));
    FAIL() << "a NUL byte was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3: a NUL byte"), std::string::npos) << e.what();
  }
  try {
    read_batch_list(write("a.csv\n" + std::string(5000, 'x') + "\n"));
    FAIL() << "a 5000-byte path was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2: a path of 5000 bytes"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_batch_list((dir_ / "missing.list").string()), Error);
}

}  // namespace
}  // namespace anisofit
