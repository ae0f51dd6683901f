// Session logs to pictures.
#include "render/session_images.h"

#include <cstdio>
#include <filesystem>

#include "learning/session_log.h"
#include "render/planner_drawing.h"
#include "worlds/input_error.h"

namespace aplnav::render {
namespace {

using nlohmann::json;

planner::LatticeOptions lattice_options(const json& j, const std::string& where) {
  planner::LatticeOptions o;
  try {
    o.spacing_m = j.at("spacing_m").get<double>();
    o.robot_radius_m = j.at("robot_radius_m").get<double>();
    o.v_max_mps = j.at("v_max_mps").get<double>();
    o.connectivity = j.at("connectivity").get<int>();
  } catch (const json::exception& e) {
    throw InputError(where + ": the header's context.lattice is incomplete (" + e.what() + ")");
  }
  return o;
}

// A logged path ({"vertices", "time_s", "violated"}) as drawn.
PathDrawing logged_path(const LoggedSession& s, const json& p, const std::string& name, const std::string& where) {
  PathDrawing d;
  d.name = name;
  try {
    d.duration_s = p.at("time_s").get<double>();
    for (const int v : p.at("vertices").get<std::vector<int>>()) {
      if (v < 0 || v >= s.graph.num_vertices()) {
        throw InputError(where + ": path " + name + " names vertex " + std::to_string(v) + ", but the graph has " +
                         std::to_string(s.graph.num_vertices()) + " vertices");
      }
      d.points.push_back(s.graph.position(v));
    }
    d.violated = p.at("violated").get<std::vector<std::string>>();
    // the logged edges must join the logged vertices in this graph, or the log is not of this graph
    const auto vertices = p.at("vertices").get<std::vector<int>>();
    const auto edges = p.at("edges").get<std::vector<int>>();
    bool joined = edges.size() + 1 == vertices.size() || (edges.empty() && vertices.size() <= 1);
    for (std::size_t i = 0; joined && i < edges.size(); ++i) {
      joined = edges[i] >= 0 && edges[i] < s.graph.num_edges() && s.graph.edge(edges[i]).from == vertices[i] &&
               s.graph.edge(edges[i]).to == vertices[i + 1];
    }
    if (!joined) {
      throw InputError(where + ": path " + name + "'s edges do not join its vertices in the graph rebuilt from the "
                       "header (was the world changed since the session?)");
    }
  } catch (const json::exception& e) {
    throw InputError(where + ": path " + name + " lacks vertices, edges, time_s or violated (" + e.what() + ")");
  }
  return d;
}

std::pair<std::string, std::string> task_ends(const std::string& task) {
  const auto arrow = task.find("->");
  if (arrow == std::string::npos) return {task, ""};
  return {task.substr(0, arrow), task.substr(arrow + 2)};
}

}  // namespace

std::unique_ptr<LoggedSession> load_logged_session(const std::string& log_path) {
  auto s = std::make_unique<LoggedSession>();
  s->log_path = log_path;
  s->header = learning::read_log_header(log_path);
  s->records = learning::read_log(log_path, false);
  const std::string where = "session log " + log_path + ":1";
  const json context = s->header.value("context", json::object());
  if (!context.contains("world") || !context.contains("rules_yaml") || !context.contains("lattice")) {
    throw InputError(where + ": the header's context lacks world, rules_yaml or lattice; it was not written by "
                     "aplnav learn or aplnav study");
  }

  // what the session ran on, rebuilt from the header
  s->world = load_world(context["world"].get<std::string>());
  s->rules = planner::parse_rules(context["rules_yaml"].get<std::string>(), context.value("rules", std::string("rules")));
  s->graph = planner::build_lattice_graph(s->world, lattice_options(context["lattice"], where));
  planner::ConstraintOptions co;
  co.eps = context.value("eps", 0.01);
  s->constraints = planner::build_constraints(s->graph, s->rules, co);

  // the constraints must be the logged ones
  if (s->header.contains("constraints") && s->header["constraints"].is_array()) {
    const json& logged = s->header["constraints"];
    bool same = static_cast<int>(logged.size()) == s->constraints.size();
    for (int k = 0; same && k < s->constraints.size(); ++k) {
      same = logged[static_cast<std::size_t>(k)].value("id", std::string()) == s->constraints[k].id;
    }
    if (!same) {
      throw InputError(where + ": the world and rules of the header's context give other constraints than the "
                       "header lists (was the world changed since the session?)");
    }
  }
  return s;
}

int logged_queries(const LoggedSession& session) {
  int n = 0;
  for (const json& r : session.records) n += r.value("type", std::string()) == "query";
  return n;
}

QueryScene query_scene_from_log(const LoggedSession& session, int iteration) {
  // the query record of that iteration (logged 0-based)
  const json* record = nullptr;
  std::size_t line = 0;
  for (std::size_t i = 0; i < session.records.size(); ++i) {
    const json& r = session.records[i];
    if (r.value("type", std::string()) == "query" && r.value("iteration", -1) == iteration - 1) {
      record = &r;
      line = i + 1;
      break;
    }
  }
  const int n = logged_queries(session);
  if (!record) {
    throw InputError("--iteration " + std::to_string(iteration) + ": session log " + session.log_path + " has " +
                     (n == 0 ? std::string("no queries") : "queries 1.." + std::to_string(n)));
  }
  const std::string where = "session log " + session.log_path + ":" + std::to_string(line);

  QueryScene scene;
  scene.rules = rule_drawings(session.rules);
  const json best = record->value("best", json::object());
  const json alternative = record->value("alternative", json::object());
  scene.a = logged_path(session, best, "A", where);
  scene.b = logged_path(session, alternative, "B", where);
  if (scene.a.points.empty()) throw InputError(where + ": path A has no vertices");
  scene.start = scene.a.points.front();
  scene.goal = scene.a.points.back();
  const std::string task = record->value("task", std::string());
  std::tie(scene.start_label, scene.goal_label) = task_ends(task);
  scene.subtitle = "query " + std::to_string(iteration) + " of " + std::to_string(n) + ": task " + task +
                   "; A is the current path";
  return scene;
}

std::vector<double> final_weights_from_log(const LoggedSession& session) {
  for (const json& r : session.records) {
    if (r.value("type", std::string()) != "final") continue;
    std::vector<double> w;
    try {
      w = r.at("w_final").get<std::vector<double>>();
    } catch (const json::exception& e) {
      throw InputError("session log " + session.log_path + ": the final record has no w_final (" + e.what() + ")");
    }
    if (static_cast<int>(w.size()) != session.constraints.size()) {
      throw InputError("session log " + session.log_path + ": w_final has " + std::to_string(w.size()) +
                       " weights for " + std::to_string(session.constraints.size()) + " constraints");
    }
    return w;
  }
  throw InputError("session log " + session.log_path +
                   " has no final record: the session has not finished (resume it with aplnav learn --resume)");
}

struct QueryImageWriter::Gl {
  ScratchDir dir{"aplnav-render"};
  WorldModel model;
  GlContext context;
  std::unique_ptr<Renderer> renderer;
};

QueryImageWriter::QueryImageWriter(const World& world, const planner::RuleSet& rules,
                                   const planner::LatticeGraph& graph, const learning::Problem& problem, std::string dir,
                                   QueryImageOptions options)
    : world_(world), rules_(rules), graph_(graph), problem_(problem), dir_(std::move(dir)), options_(options) {}

QueryImageWriter::~QueryImageWriter() = default;

std::string QueryImageWriter::write(const learning::Query& query) {
  // the renderer, once
  if (!gl_) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw InputError("--images " + dir_ + ": cannot create the folder: " + ec.message());
    gl_ = std::make_unique<Gl>();
    gl_->model = build_world_model(world_, gl_->dir.path());
    RendererOptions ro;
    ro.max_width = options_.width;
    ro.max_height = options_.height;
    gl_->renderer = std::make_unique<Renderer>(gl_->context, *gl_->model.model, ro);
  }

  // the two paths as the learner sees them
  QueryScene scene;
  scene.rules = rule_drawings(rules_);
  auto drawing = [&](const learning::PathInfo& p, const char* name) {
    PathDrawing d;
    d.name = name;
    d.duration_s = p.time_s;
    for (const int v : p.vertices) d.points.push_back(graph_.position(v));
    d.violated = problem_.violated_rules(p);
    return d;
  };
  scene.a = drawing(query.best, "A");
  scene.b = drawing(query.alternative, "B");
  const planner::GraphTask& task = graph_.tasks()[static_cast<std::size_t>(query.task)];
  scene.start = graph_.position(task.source);
  scene.goal = graph_.position(task.target);
  std::tie(scene.start_label, scene.goal_label) = task_ends(task.name);
  scene.subtitle = "query " + std::to_string(query.iteration + 1) + ": task " + task.name + "; A is the current path";

  const QueryImage image = render_query_image(*gl_->renderer, world_, scene, options_);
  char name[32];
  std::snprintf(name, sizeof(name), "query_%02d.png", query.iteration + 1);
  const std::string path = (std::filesystem::path(dir_) / name).string();
  write_png(path, image.image.width, image.image.height, 3, image.image.pixels);
  written_.push_back(path);
  return path;
}

}  // namespace aplnav::render
