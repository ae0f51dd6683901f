// Fuzzes the session log reader (learning/session_log.h parse_session_log) and what the commands read from
// a log after it: each query record by iteration and, for a finished session, its report.
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "learning/session_log.h"

using namespace aplnav;
using namespace aplnav::learning;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SessionLog log;
  if (!fuzz::accepts([&] { log = parse_session_log(fuzz::text(data, size), "fuzz.jsonl"); })) return 0;
  const int n = log.queries();
  for (int i = 0; i <= n + 1; ++i) fuzz::accepts([&] { (void)log.query(i); });
  if (log.final_record()) fuzz::accepts([&] { (void)report_from_log(log); });
  return 0;
}
