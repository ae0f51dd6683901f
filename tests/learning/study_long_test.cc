// The paper-sized synthetic study (31 participants x 20 iterations on the facility, about a minute on
// two cores): CTest label `long`, run by `make test-long`, not by `make test`.
#include "learning/study.h"

#include <unistd.h>

#include <filesystem>

#include <catch2/catch.hpp>

#include "learning/stats.h"

using namespace aplnav::learning;
namespace fs = std::filesystem;

TEST_CASE("study: the paper-sized study on the facility improves the task time ratio") {
  const fs::path dir = fs::temp_directory_path() / ("aplnav_study_long_" + std::to_string(::getpid()));
  StudyOptions o;
  o.out_dir = dir.string();
  const StudyResult r = run_study(o);
  REQUIRE(r.rows.size() == 31);
  std::vector<double> ti, tf;
  for (const ParticipantRow& row : r.rows) {
    ti.push_back(row.time_ratio_task_initial);
    tf.push_back(row.time_ratio_task_final);
    CHECK(row.iterations <= 20);
  }
  // the direction the paper reports: the final specifications are faster
  CHECK(summarize(tf).mean < summarize(ti).mean);
  CHECK(paired_t_test(ti, tf, Tail::kLess).p < 0.01);
  fs::remove_all(dir);
}
