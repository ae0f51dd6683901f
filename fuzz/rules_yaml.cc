// Fuzzes the rules.yaml reader (worlds/rules.h parse_rules) and the check against the tiny world's map
// rectangle; rules it accepts must survive a round trip through rules_yaml() unchanged.
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "worlds/rules.h"

using namespace aplnav;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RuleSet rules;
  if (!fuzz::accepts([&] { rules = parse_rules(fuzz::text(data, size), "fuzz/rules.yaml"); })) return 0;
  fuzz::accepts([&] { check_rules_on_map(rules, MapRect{Vec2(0, 0), 0.3, Vec2(12, 8)}); });
  // what is written reads back as the same rules
  const std::string once = rules_yaml(rules);
  RuleSet again;
  try {
    again = parse_rules(once, "fuzz/rules-again.yaml");
  } catch (const InputError& e) {
    fuzz::finding(std::string("rules_yaml() wrote rules that parse_rules() refuses: ") + e.what() + "\n" + once);
  }
  if (rules_yaml(again) != once) fuzz::finding("rules_yaml() does not read back as the same rules:\n" + once);
  return 0;
}
