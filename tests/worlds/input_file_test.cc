// Checking the files a user names (worlds/input_file.h).
#include "worlds/input_file.h"

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/errors.h"

using aplnav::InputError;
using aplnav::require_input_file;
using aplnav::require_output_file;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

TEST_CASE("input file: a folder, a device, a missing file and an empty name are each named as such") {
  TempDir dir;
  const std::string file = dir.write("script.txt", "0 end\n");
  CHECK_NOTHROW(require_input_file(file, "command script"));
  // an empty file is a file: what it lacks is for its reader to say
  CHECK_NOTHROW(require_input_file(dir.write("empty.txt", ""), "command script"));
  CHECK_THROWS_WITH(require_input_file(dir.path().string(), "command script"),
                    Contains("command script '" + dir.path().string() + "' is a folder"));
  CHECK_THROWS_WITH(require_input_file("/dev/null", "session log"),
                    Contains("session log '/dev/null' is not a regular file"));
  CHECK_THROWS_WITH(require_input_file(dir.file("nothere.jsonl"), "trial log"),
                    Contains("trial log '" + dir.file("nothere.jsonl") + "' does not exist"));
  CHECK_THROWS_WITH(require_input_file("", "robot description"), Contains("robot description: the file name is empty"));
}

TEST_CASE("output file: a folder or a file in a missing folder is refused before anything is written") {
  TempDir dir;
  CHECK_NOTHROW(require_output_file(dir.file("new.jsonl"), "--record"));
  CHECK_NOTHROW(require_output_file(dir.write("old.jsonl", "x"), "--record"));
  CHECK_THROWS_WITH(require_output_file(dir.path().string(), "--record"), Contains("is a folder"));
  CHECK_THROWS_WITH(require_output_file(dir.file("sub/t.jsonl"), "--record"),
                    Contains("its folder '" + dir.file("sub") + "' does not exist"));
}
