// Fuzzes the teleoperation command script reader (sim/teleop_source.h parse_command_script): accepted
// scripts have finite, non-decreasing times and replay through a ScriptSource.
#include <cmath>
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "sim/teleop_source.h"

using namespace aplnav;
using namespace aplnav::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CommandScript script;
  if (!fuzz::accepts([&] { script = parse_command_script(fuzz::text(data, size), "fuzz.script"); })) return 0;
  double last = 0;
  for (const ScriptEvent& e : script.events) {
    if (!std::isfinite(e.t_s) || e.t_s < last) fuzz::finding("an accepted event time is not finite or goes back");
    if (!std::isfinite(e.twist.v_mps) || !std::isfinite(e.twist.omega_radps)) fuzz::finding("an accepted twist is not finite");
    last = e.t_s;
  }
  // replayed at each event's time and past the last
  ScriptSource source(script, KeyMapping{});
  for (const ScriptEvent& e : script.events) {
    if (source.poll(e.t_s).end) break;
  }
  fuzz::accepts([&] { (void)source.poll(last + 2.0); });
  return 0;
}
