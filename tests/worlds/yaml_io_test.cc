// The YAML reader every aplnav file goes through (worlds/yaml_io.h): what it refuses before any field is read.
#include "worlds/yaml_io.h"

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/errors.h"
#include "worlds/geometry.h"

using aplnav::InputError;
using aplnav::parse_yaml_text;
using Catch::Matchers::Contains;

TEST_CASE("yaml: a field given twice is refused naming both lines, at any depth") {
  // yaml-cpp keeps both entries and a lookup finds the first: the second value would be ignored
  CHECK_THROWS_WITH(parse_yaml_text("image: map.pgm\nresolution: 0.1\nresolution: 0.05\n", "map.yaml"),
                    Contains("map.yaml:3:1") && Contains("field 'resolution' is given twice") &&
                        Contains("first at line 2"));
  CHECK_THROWS_WITH(parse_yaml_text("rules:\n  - {id: a, type: avoid, type: speed_limit}\n", "rules.yaml"),
                    Contains("rules.yaml:2:26") && Contains("'type' is given twice"));
  CHECK_THROWS_WITH(parse_yaml_text("areas:\n  - id: a\n    kind: storage\n    kind: loading_dock\n", "world.yaml"),
                    Contains("world.yaml:4:5") && Contains("'kind' is given twice") && Contains("first at line 3"));
  // the same key in two different mappings, and repeated values, are fine
  CHECK_NOTHROW(parse_yaml_text("a: {x: 1}\nb: {x: 1}\nc: [1, 1, 1]\n", "ok.yaml"));
}

TEST_CASE("yaml: a second document after '---' is refused, a leading or trailing marker is not") {
  CHECK_THROWS_WITH(parse_yaml_text("image: a.pgm\n---\nimage: b.pgm\n", "map.yaml"),
                    Contains("map.yaml:3:1") && Contains("a second YAML document"));
  CHECK(parse_yaml_text("---\nimage: a.pgm\n", "map.yaml").root["image"].Scalar() == "a.pgm");
  CHECK(parse_yaml_text("image: a.pgm\n---\n", "map.yaml").root["image"].Scalar() == "a.pgm");
  CHECK(parse_yaml_text("%YAML 1.2\n---\nimage: a.pgm\n", "map.yaml").root["image"].Scalar() == "a.pgm");
  // found by fuzzing: yaml-cpp's LoadAll never ended on a stray closing bracket (memory without bound);
  // the one document is parsed, the marker found in the text
  CHECK_FALSE(parse_yaml_text(", 0, 5]\nnegate: false\nimage: \"m.pgm\"\n", "map.yaml").root.IsMap());
}

TEST_CASE("yaml: nested aliases are checked once each, not once per use") {
  // 9^8 (43 million) uses of one scalar through aliases: a walk that follows every alias would not end
  std::string text = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'h'; ++c) {
    const char prev = static_cast<char>(c - 1);
    text += std::string(1, c) + ": &" + c + " [";
    for (int i = 0; i < 9; ++i) text += std::string(i ? ", " : "") + "*" + prev;
    text += "]\n";
  }
  CHECK_NOTHROW(parse_yaml_text(text, "aliases.yaml"));
  CHECK_THROWS_WITH(parse_yaml_text(text + "a: 1\n", "aliases.yaml"), Contains("'a' is given twice"));
}

TEST_CASE("yaml: binary data (an image given as YAML) is refused as such, not as a syntax error") {
  CHECK_THROWS_WITH(parse_yaml_text(std::string("P5\n# x\n2 1\n255\n") + std::string(1, '\0') + "\xff", "map.pgm"),
                    Contains("map.pgm:5: holds binary data (a NUL byte), not YAML text"));
}

TEST_CASE("yaml: a list of points longer than any outline is refused before it is checked") {
  std::string text = "polygon: [";
  for (std::size_t i = 0; i <= aplnav::kMaxPolygonPoints; ++i) text += std::string(i ? ", " : "") + "[0, 0]";
  text += "]\n";
  const aplnav::YamlDoc doc = parse_yaml_text(text, "rules.yaml");
  CHECK_THROWS_WITH(aplnav::read_points(doc, doc.root["polygon"], "rule 'a' polygon"),
                    Contains("rules.yaml:1:10") && Contains("10001 points") && Contains("simplify"));
}
