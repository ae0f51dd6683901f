// Pictures of learning sessions (learning/): the query of a logged iteration, the initial beside the
// final specification of a log, and the images of a live session's queries as they are asked.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/problem.h"
#include "learning/session.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/rules.h"
#include "render/query_image.h"
#include "render/world_scene.h"

namespace aplnav::render {

// A session log with the world, rules, graph and constraints its header's context names, rebuilt.
struct LoggedSession {
  std::string log_path;
  nlohmann::json header;
  std::vector<nlohmann::json> records;
  World world;
  planner::RuleSet rules;
  planner::LatticeGraph graph;
  planner::ConstraintSet constraints;
};

// Reads a log written by `aplnav learn` or `aplnav study` and rebuilds what it ran on.
// @throws InputError naming the file (and line) for an unreadable log, a header without the context
//   (world, rules_yaml, lattice), or constraints that differ from the header's.
std::unique_ptr<LoggedSession> load_logged_session(const std::string& log_path);

// The number of queries the log holds.
int logged_queries(const LoggedSession& session);

// The query of `iteration` (1-based, as sessions print it): A the current best path, B the
// alternative, with durations and violated rules as logged.
// @throws InputError if the log has no such query (names the range it has).
QueryScene query_scene_from_log(const LoggedSession& session, int iteration);

// w_final of the log's final record.
// @throws InputError if the session has not finished (no final record) or the vector has the wrong size.
std::vector<double> final_weights_from_log(const LoggedSession& session);

// Writes the image of each query of a live session as `dir`/query_NN.png (NN the 1-based iteration),
// through one renderer made at the first query. Hand `callback()` to learning::RunOptions::on_query.
class QueryImageWriter {
 public:
  // `problem`'s tasks must be `graph`'s (a learning::PlannerProblem on it); all must outlive the writer.
  QueryImageWriter(const World& world, const planner::RuleSet& rules, const planner::LatticeGraph& graph,
                   const learning::Problem& problem, std::string dir, QueryImageOptions options = {});
  ~QueryImageWriter();

  // Draws and writes one query's image; returns its path.
  // @throws InputError if the folder cannot be written.
  std::string write(const learning::Query& query);
  // The paths written so far.
  const std::vector<std::string>& written() const { return written_; }

 private:
  struct Gl;
  const World& world_;
  const planner::RuleSet& rules_;
  const planner::LatticeGraph& graph_;
  const learning::Problem& problem_;
  std::string dir_;
  QueryImageOptions options_;
  std::unique_ptr<Gl> gl_;
  std::vector<std::string> written_;
};

}  // namespace aplnav::render
