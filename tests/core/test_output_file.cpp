// Outputs written whole: links followed, devices left alone, nothing left behind.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace kinoatlas {
namespace {

TEST(OutputFile, WritesWholeFollowsLinksAndLeavesDevicesAndNothingBehind) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::test_dir()) / "output_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "plan.json").string();
  write_file_atomically(file, "first");
  write_file_atomically(file, "second, longer");
  EXPECT_EQ(testing::read_text(file), "second, longer");
  // A link keeps being a link; the file it names gets the text.
  fs::create_symlink("target.json", dir / "link.json");
  write_file_atomically((dir / "link.json").string(), "through the link");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "link.json")));
  EXPECT_EQ(testing::read_text((dir / "target.json").string()), "through the link");
  // A device is written to, never replaced by a file.
  write_file_atomically("/dev/null", "discarded");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  // Failures name the path; no temporary file is left beside the target.
  try {
    write_file_atomically((dir / "missing" / "x.json").string(), "never");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "missing" / "x.json").string());
  }
  EXPECT_THROW(write_file_atomically(dir.string(), "a directory"), InputError);
  EXPECT_THROW(write_file_atomically("", "no name"), InputError);
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) entries += entry.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0) << "temporary files left in " << dir;
}

}  // namespace
}  // namespace kinoatlas
