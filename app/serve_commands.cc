// `aplnav serve` (the study interface for real participants) and `aplnav study export` (its database as files).
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/flags.h"
#include "learning/name_list.h"
#include "learning/policy.h"
#include "planner/readiness.h"
#include "planner/scenario.h"
#include "study/db.h"
#include "study/export.h"
#include "study/planner_preview.h"
#include "study/learner.h"
#include "study/query_renderer.h"
#include "study/results.h"
#include "study/scenarios.h"
#include "study/server.h"
#include "learning/study.h"
#include "worlds/data_dir.h"
#include "worlds/errors.h"
#include "worlds/world.h"
#include "worlds/yaml_io.h"

namespace aplnav::app {
namespace {

struct ServeOptions {
  ScenarioFlags scenario;  // the conditions' scenario where the design does not set it (no --rules, --session)
  RobotFlags robot;        // --robot: its footprint and top speed give --radius and --v-max
  bool radius_given = false, v_max_given = false;
  std::string db = "study.db";
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string tls_cert;  // HTTPS: certificate chain and private key, PEM ("": plain HTTP)
  std::string tls_key;
  std::string web_dir;  // "" for study/web of the data folder
  int iterations = 20;
  std::uint64_t seed = 1;
  std::string policy = "minvertex";
  std::string learner = "feasible";
  std::string sample = "5";
  bool images = true;
  int workers = 2;
  std::vector<std::string> allow_origins;
  std::string participants;  // allow-list file ("": anyone may register)
  std::string consent;       // consent text file ("": the built-in text)
  std::string design;        // study design file ("": one condition from the flags above)
  bool show_sus_score = false;  // the done page shows the participant's SUS score (one condition)
  std::string export_dir;    // the experimenter's exports ("": <db>.exports beside the database)
};

study::StudyServer* g_server = nullptr;  // for the signal handler only

extern "C" void stop_on_signal(int) {
  if (g_server) g_server->stop();
}

// The flag of a scenario field (study/scenarios.h): "v_max" -> "--v-max".
std::string flag_name(std::string key) {
  std::replace(key.begin(), key.end(), '_', '-');
  return "--" + key;
}

// The scenario options of a condition: its design fields over the flags; a robot's (the condition's,
// else --robot) footprint radius + 2 cm and min(1.0, 80% of its top speed) as radius and v_max where
// neither the design nor a flag sets them (scenario_options, as aplnav teleop).
// @throws InputError naming the flag or the design file's line for a bad value or robot.
planner::ScenarioOptions condition_options(const ServeOptions& opt, const study::StudyCondition& c) {
  // the flags, checked by name
  ScenarioFlags f = opt.scenario;
  const std::string urdf = c.robot.empty() ? opt.robot.robot : c.robot;
  const std::string robot_where =
      c.robot.empty() ? "--robot" : c.field_where.at("robot") + ": condition '" + c.name + "': robot";
  std::optional<models::DiffDriveRobot> robot;
  if (!urdf.empty()) {
    RobotFlags rf = opt.robot;
    rf.robot = urdf;
    try {
      robot = load_robot(rf);
    } catch (const InputError& e) {
      throw InputError(robot_where + " " + urdf + ": " + e.what());
    }
    if (!opt.radius_given) f.radius_m = 0;  // the robot's
    if (!opt.v_max_given) f.v_max_mps = 0;
  }
  planner::ScenarioOptions o = robot ? scenario_options(f, robot->footprint_radius_m, robot->max_speed_mps())
                                     : scenario_options(f);
  o.rules_path = "none";
  const nlohmann::json flags = nlohmann::json::parse(study::scenario_record(o));
  for (const auto& [key, value] : flags.items()) {
    if (const std::string problem = study::scenario_field_problem(key, value); !problem.empty()) {
      throw InputError(flag_name(key) + " " + problem);
    }
  }

  // the design's fields over them
  study::apply_scenario_fields(o, c.scenario, c.where.empty() ? "the server's flags" : c.where);
  if (robot && o.lattice.v_max_mps > robot->max_speed_mps() + 1e-9) {
    const std::string field = c.scenario.contains("v_max")
                                  ? c.field_where.at("v_max") + ": condition '" + c.name + "': v_max"
                                  : std::string("--v-max");
    throw InputError(field + " " + std::to_string(o.lattice.v_max_mps) + " m/s exceeds the top speed of robot " +
                     robot->name + " (" + std::to_string(robot->max_speed_mps()) + " m/s); give a lower speed");
  }
  return o;
}

int run_serve(const ServeOptions& opt) {
  const study::ServeLock lock(opt.db);  // one server per database
  study::StudyDb db(opt.db);
  study::ServerOptions sopt;
  sopt.web_dir = opt.web_dir.empty() ? data_path("study/web") : opt.web_dir;
  sopt.iterations = opt.iterations;
  sopt.seed = opt.seed;
  sopt.allowed_origins = opt.allow_origins;
  sopt.tls_cert_file = opt.tls_cert;
  sopt.tls_key_file = opt.tls_key;
  if (!opt.participants.empty()) sopt.allowed_participants = study::load_participant_list(opt.participants);
  if (!opt.consent.empty()) sopt.consent_text = study::load_consent_text(opt.consent);
  // the conditions: the design file's, or one ("default") from the flags
  if (!opt.design.empty()) {
    sopt.design = study::load_design(opt.design);
  } else {
    study::StudyCondition c;
    c.policy = learning::checked_policy_name(opt.policy);
    c.learner = opt.learner;
    learning::parse_learner_model(opt.learner, "--learner");
    c.sample = parse_sample(opt.sample);
    c.iterations = opt.iterations;
    // the same checks as for one session (e.g. volume and infogain need the bayes learner)
    learning::SessionOptions check;
    check.policy.name = c.policy;
    check.learner.model = learning::parse_learner_model(opt.learner, "--learner");
    learning::check_session_options(check);
    sopt.design = study::single_condition_design(c);
    sopt.design.show_sus_score = opt.show_sus_score;
  }
  // each condition's scenario (conditions with equal ones share one graph), kept with the study
  std::vector<study::ConditionScenario> wanted;
  for (const study::StudyCondition& c : sopt.design.conditions) {
    // where each field comes from: the design's line, else its flag
    std::map<std::string, std::string> field_where;
    planner::ScenarioOptions keys;
    study::for_each_scenario_field(keys, [&](const char* key, const auto&, bool design) {
      if (!design) return;
      if (const auto it = c.field_where.find(key); it != c.field_where.end()) {
        field_where[key] = it->second;
      } else {
        field_where[key] = flag_name(key) + ", the server's flags";
      }
    });
    wanted.push_back({c.name, condition_options(opt, c), c.where.empty() ? "the server's flags" : c.where,
                      field_where});
  }
  // each distinct scenario checked as `aplnav world check` checks a world for a study (every task
  // endpoint snaps within the tolerance to a vertex it can see, every task has a path, no point of
  // interest enclosed) before anything is built, stored or served
  std::set<std::string> checked;
  for (const study::ConditionScenario& c : wanted) {
    if (!checked.insert(study::scenario_record(c.options)).second) continue;
    planner::Readiness readiness;
    try {
      readiness = planner::check_readiness(c.options);
    } catch (const InputError& e) {
      throw InputError(c.where + ": condition '" + c.condition + "': " + e.what());
    }
    if (!readiness.ready()) {
      throw InputError(c.where + ": condition '" + c.condition + "': " + readiness.message() +
                       "\n(aplnav world check with the same flags gives the details)");
    }
  }
  const study::StudyScenarios scenarios = study::StudyScenarios::build(wanted);
  for (int k = 0; k < scenarios.size(); ++k) print_warnings(scenarios.at(k));
  study::keep_condition_scenarios(db, wanted);
  const study::ConditionWorlds worlds = scenarios.worlds();
  // the preview on the planner, the interaction on the learning session with OSMesa query images
  study::PlannerPreview preview(scenarios);
  std::unique_ptr<study::OsmesaQueryRenderer> renderer;
  if (opt.images) renderer = std::make_unique<study::OsmesaQueryRenderer>(worlds.all());
  study::LearnerSettings threads;
  threads.workers = opt.workers;
  std::map<std::string, study::LearnerSettings> conditions;
  for (const study::StudyCondition& c : sopt.design.conditions) conditions[c.name] = study::condition_settings(c, threads);
  study::LearnerInteraction interaction(scenarios, threads, conditions, renderer.get());
  // finished participants measured for the export in the background, at the lowest priority
  study::BackgroundMeasurer measurer(db, scenarios);
  sopt.on_interaction_end = [&measurer](std::int64_t id) { measurer.add(id); };
  for (const study::ParticipantRecord& p : db.participants()) measurer.add(p.id);
  // the experimenter's view: its token, its exports, and a withdrawal's session forgotten
  sopt.admin_token = study::random_token();
  study::BackgroundExport exporter(db, scenarios, opt.export_dir.empty() ? opt.db + ".exports" : opt.export_dir);
  sopt.exporter = &exporter;
  sopt.on_withdraw = [&interaction](std::int64_t id) { interaction.forget(id); };
  study::StudyServer server(worlds, db, &interaction, &preview, sopt);
  server.bind(opt.host, opt.port);
  std::printf("aplnav serve: world %s, database %s, %zu participant(s) so far\n", scenarios.world_names().c_str(),
              opt.db.c_str(), db.participants().size());
  std::printf("aplnav serve: consent text version %s (%s)\n", study::consent_version(sopt.consent_text).c_str(),
              opt.consent.empty() ? "built in" : opt.consent.c_str());
  if (!sopt.allowed_participants.empty()) {
    std::printf("aplnav serve: only the %zu participant id(s) listed in %s may register\n",
                sopt.allowed_participants.size(), opt.participants.c_str());
  }
  std::printf("aplnav serve: %zu condition(s)", sopt.design.conditions.size());
  for (const study::StudyCondition& c : sopt.design.conditions) {
    std::printf(" %s (%s, %s, %d iterations)", c.name.c_str(), c.policy.c_str(), c.learner.c_str(), c.iterations);
  }
  std::printf(", assignment %s\n", study::to_string(sopt.design.assignment).c_str());
  for (const study::StudyCondition& c : sopt.design.conditions) {
    const planner::Scenario& sc = scenarios.of(c.name);
    std::printf("aplnav serve: condition %s on world %s, lattice %s m, radius %s m, v_max %s m/s, %d-connected, "
                "eps %s (%d vertices)\n",
                c.name.c_str(), sc.world().name.c_str(), shortest_number(sc.lattice().spacing_m).c_str(),
                shortest_number(sc.lattice().robot_radius_m).c_str(), shortest_number(sc.lattice().v_max_mps).c_str(),
                sc.lattice().connectivity, shortest_number(sc.eps()).c_str(), sc.graph().num_vertices());
  }
  std::printf("aplnav serve: experimenter's view %s/admin#token=%s (the token changes at each start; "
              "keep it from participants)\n",
              server.origin().c_str(), sopt.admin_token.c_str());
  std::printf("listening on %s/\n", server.origin().c_str());
  std::fflush(stdout);
  g_server = &server;
  std::signal(SIGINT, stop_on_signal);
  std::signal(SIGTERM, stop_on_signal);
  server.run();
  g_server = nullptr;
  std::printf("aplnav serve: stopped\n");
  return 0;
}

}  // namespace

void add_serve_commands(CLI::App& app, Action& action) {
  // serve
  auto serve = std::make_shared<ServeOptions>();
  CLI::App* s = app.add_subcommand("serve", "Run the study interface: a web page for participants (draw rules, "
                                            "choose between paths, questionnaires) backed by SQLite");
  // the scenario: the shared flags without --rules (each participant draws theirs) and --session
  ScenarioFlagSet scenario_set;
  scenario_set.rules = false;
  scenario_set.session = false;
  add_scenario_flags(s, serve->scenario, scenario_set);
  s->get_option("--radius")->description(
      "Robot radius kept clear of obstacles [m] (default 0.3; with --robot or a condition's robot: its footprint "
      "radius + 0.02)");
  s->get_option("--v-max")->description(
      "Full speed [m/s]; the parallel edges run at half of it (default 1.0; with --robot or a condition's robot: "
      "min(1.0, 80% of its top speed))");
  add_robot_flags(s, serve->robot);
  s->remove_option(s->get_option("--max-accel"));  // nothing is driven here
  s->get_option("--robot")->description(
      "Robot URDF whose footprint radius and top speed give --radius and --v-max (default: none, 0.3 m and 1.0 m/s)");
  s->add_option("--db", serve->db, "SQLite study database, created if missing (default: study.db)");
  s->add_option("--host", serve->host, "Address to listen on (default: 127.0.0.1, this machine only)");
  s->add_option("--port", serve->port, "TCP port (default: 8080; 0 picks a free one)");
  CLI::Option* iterations =
      s->add_option("--iterations", serve->iterations, "Iteration budget of the interaction phase (1..20, default 20)");
  s->add_option("--seed", serve->seed, "Study seed; each participant's session seed derives from it and their id");
  s->add_option("--web", serve->web_dir, "Folder of the page's files (default: study/web of aplnav's data folder)");
  CLI::Option* policy = s->add_option("--policy", serve->policy, "Query policy of the learner: " +
                                               learning::name_list(learning::policy_names()) +
                                               " (default minvertex, as in the study)");
  CLI::Option* learner = s->add_option("--learner", serve->learner, "Learner model: feasible (the paper's, default) or bayes (a posterior; "
                                             "needed by volume and infogain)");
  CLI::Option* sample = s->add_option("--sample", serve->sample, "Tasks sampled per query by Algorithm 3: a number (default 5, as "
                                           "in the study) or all");
  s->add_option("--allow-origin", serve->allow_origins,
                 "An origin besides the served address that participants' pages come from, e.g. "
                 "https://study.example.org (a reverse proxy's or a DNS name's); repeatable");
  s->add_option("--tls-cert", serve->tls_cert,
                 "Serve HTTPS only, with this certificate chain (PEM: the server's certificate, then its "
                 "intermediates); needs --tls-key");
  s->add_option("--tls-key", serve->tls_key,
                 "The private key of --tls-cert (PEM, without passphrase; keep it readable only by the user "
                 "running serve)");
  s->add_option("--participants", serve->participants,
                 "Allow-list: a file of the participant ids that may register, one a line ('#' comments; case "
                 "and surrounding spaces do not matter); others are refused");
  s->add_option("--consent", serve->consent,
                 "The welcome page's information and consent text (plain UTF-8, paragraphs separated by blank "
                 "lines; default: a short built-in text); stored under its version with each participant's consent");
  s->add_option("--workers", serve->workers, "Threads running participants' learning sessions in parallel "
                                             "(default 2; each participant stays on one)");
  s->add_flag("!--no-images", serve->images, "Show no rendered query images (the page draws the paths itself)");
  CLI::Option* show_sus =
      s->add_flag("--show-sus-score", serve->show_sus_score,
                  "Show each participant their own System Usability Scale score on the last page (default: not "
                  "shown); with --design, the design's show_sus_score says it");
  s->add_option("--design", serve->design,
                "Study design file: conditions (policy, learner, sample, iterations, seed rule, and their own "
                "world, lattice, radius, v_max, connectivity, eps or robot over the scenario flags) and how "
                "participants are assigned to them (balanced, latin_square or a table); instead of --policy, "
                "--learner, --sample and --iterations")
      ->excludes(iterations)
      ->excludes(policy)
      ->excludes(learner)
      ->excludes(sample)
      ->excludes(show_sus);
  s->add_option("--export-dir", serve->export_dir,
                "Folder of the exports started from the experimenter's view (default: DB.exports beside the "
                "database)");
  s->callback([serve, s, &action] {
    serve->radius_given = s->count("--radius") > 0;
    serve->v_max_given = s->count("--v-max") > 0;
    action = [serve] { return run_serve(*serve); };
  });

  // export
  auto db_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto export_world = std::make_shared<std::string>();
  auto no_global = std::make_shared<bool>(false);
  // `aplnav study export`: a subcommand of the synthetic study's command, which app/learn_commands.cc
  // registers first (add_learn_commands runs before add_serve_commands in main.cc)
  CLI::App* e = app.get_subcommand("study")->add_subcommand("export", "Write the database of a study run with aplnav serve as files: the "
                                             "study's participants.csv and results table, the responses, answers, "
                                             "questionnaires, rules, a codebook and each finished participant's "
                                             "session log");
  e->add_option("--db", *db_path, "The study database")->required()->check(CLI::ExistingFile);
  e->add_option("--out", *out_dir, "Folder to write into")->required();
  e->add_option("--world", *export_world,
                 "The world of conditions the database keeps no scenario for (a database of an aplnav serve from "
                 "before scenarios were kept; default: the embedded facility); stored scenarios are used as stored");
  e->add_flag("--no-global", *no_global, "Leave out the global time ratio (one search per vertex, the slow part)");
  e->callback([db_path, out_dir, export_world, no_global, &action] {
    action = [db_path, out_dir, export_world, no_global] {
      study::StudyDb db(*db_path);
      study::StudyResultsOptions ropt;
      ropt.global_metrics = !*no_global;
      // each condition's scenario as the database keeps it; --world for those it keeps none of
      planner::ScenarioOptions fallback;
      fallback.world = *export_world;
      fallback.rules_path = "none";
      bool used_fallback = false;
      const auto stored = study::stored_condition_scenarios(db, fallback, &used_fallback);
      if (!used_fallback && !export_world->empty()) {
        std::fprintf(stderr, "aplnav: warning: --world %s is not used: the database keeps every condition's scenario\n",
                     export_world->c_str());
      }
      const study::StudyScenarios scenarios = study::StudyScenarios::build(stored);
      for (int k = 0; k < scenarios.size(); ++k) print_warnings(scenarios.at(k));
      const study::ExportSummary summary = study::export_study(db, scenarios, *out_dir, ropt);
      std::printf("exported %d participant(s), %d answer(s), %d session log(s) to %s\n", summary.participants,
                  summary.answers, summary.session_logs, out_dir->c_str());
      for (const std::string& f : summary.files) std::printf("  %s\n", f.c_str());
      for (const std::string& why : summary.left_out) {
        std::printf("  not in participants.csv, results.txt and sessions/: %s\n", why.c_str());
      }
      return 0;
    };
  });
}

}  // namespace aplnav::app
