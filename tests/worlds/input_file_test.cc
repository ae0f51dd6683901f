// Checking the files a user names (worlds/input_file.h).
#include "worlds/input_file.h"

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/errors.h"

using aplnav::InputError;
using aplnav::reject_non_regular_file;
using aplnav::require_output_file;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

TEST_CASE("input file: a folder or a device is named as such, a missing file is left to its reader") {
  TempDir dir;
  CHECK_NOTHROW(reject_non_regular_file(dir.write("script.txt", "0 end\n"), "command script"));
  // an empty file is a file: what it lacks is for its reader to say
  CHECK_NOTHROW(reject_non_regular_file(dir.write("empty.txt", ""), "command script"));
  CHECK_NOTHROW(reject_non_regular_file(dir.file("nothere.jsonl"), "trial log"));
  CHECK_THROWS_WITH(reject_non_regular_file(dir.path().string(), "command script"),
                    Contains("command script '" + dir.path().string() + "' is a folder"));
  CHECK_THROWS_WITH(reject_non_regular_file("/dev/null", "session log"),
                    Contains("session log '/dev/null' is not a regular file"));
}

TEST_CASE("output file: a folder or a file in a missing folder is refused before anything is written") {
  TempDir dir;
  CHECK_NOTHROW(require_output_file(dir.file("new.jsonl"), "--record"));
  CHECK_NOTHROW(require_output_file(dir.write("old.jsonl", "x"), "--record"));
  CHECK_THROWS_WITH(require_output_file(dir.path().string(), "--record"), Contains("is a folder"));
  CHECK_THROWS_WITH(require_output_file(dir.file("sub/t.jsonl"), "--record"),
                    Contains("its folder '" + dir.file("sub") + "' does not exist"));
}
