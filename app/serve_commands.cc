// `aplnav serve` (the study interface for real participants) and `aplnav study export` (its database as files).
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/flags.h"
#include "learning/name_list.h"
#include "learning/policy.h"
#include "planner/scenario.h"
#include "study/db.h"
#include "study/export.h"
#include "study/planner_preview.h"
#include "study/learner.h"
#include "study/query_renderer.h"
#include "study/results.h"
#include "study/server.h"
#include "learning/study.h"
#include "worlds/data_dir.h"
#include "worlds/errors.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

struct ServeOptions {
  std::string world;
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
  std::string export_dir;    // the experimenter's exports ("": <db>.exports beside the database)
};

study::StudyServer* g_server = nullptr;  // for the signal handler only

extern "C" void stop_on_signal(int) {
  if (g_server) g_server->stop();
}

int run_serve(const ServeOptions& opt) {
  // the study's world and graph; each participant's rules come with them
  const planner::Scenario base = study::load_study_scenario(opt.world);
  const World& world = base.world();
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
  }
  // the preview on the planner, the interaction on the learning session with OSMesa query images
  study::PlannerPreview preview(base);
  std::unique_ptr<study::OsmesaQueryRenderer> renderer;
  if (opt.images) renderer = std::make_unique<study::OsmesaQueryRenderer>(world);
  study::LearnerSettings threads;
  threads.workers = opt.workers;
  std::map<std::string, study::LearnerSettings> conditions;
  for (const study::StudyCondition& c : sopt.design.conditions) conditions[c.name] = study::condition_settings(c, threads);
  study::LearnerInteraction interaction(base, threads, conditions, renderer.get());
  // finished participants measured for the export in the background, at the lowest priority
  study::BackgroundMeasurer measurer(db, base);
  sopt.on_interaction_end = [&measurer](std::int64_t id) { measurer.add(id); };
  for (const study::ParticipantRecord& p : db.participants()) measurer.add(p.id);
  // the experimenter's view: its token, its exports, and a withdrawal's session forgotten
  sopt.admin_token = study::random_token();
  study::BackgroundExport exporter(db, base, opt.export_dir.empty() ? opt.db + ".exports" : opt.export_dir);
  sopt.exporter = &exporter;
  sopt.on_withdraw = [&interaction](std::int64_t id) { interaction.forget(id); };
  study::StudyServer server(world, db, &interaction, &preview, sopt);
  server.bind(opt.host, opt.port);
  std::printf("aplnav serve: world %s, database %s, %zu participant(s) so far\n", world.name.c_str(),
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
  s->add_option("--world", serve->world, "World folder (default: the embedded facility)");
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
  s->add_option("--design", serve->design,
                "Study design file: conditions (policy, learner, sample, iterations, seed rule) and how "
                "participants are assigned to them (balanced, latin_square or a table); instead of --policy, "
                "--learner, --sample and --iterations")
      ->excludes(iterations)
      ->excludes(policy)
      ->excludes(learner)
      ->excludes(sample);
  s->add_option("--export-dir", serve->export_dir,
                "Folder of the exports started from the experimenter's view (default: DB.exports beside the "
                "database)");
  s->callback([serve, &action] { action = [serve] { return run_serve(*serve); }; });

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
  e->add_option("--world", *export_world, "The world the study ran on (default: the embedded facility)");
  e->add_flag("--no-global", *no_global, "Leave out the global time ratio (one search per vertex, the slow part)");
  e->callback([db_path, out_dir, export_world, no_global, &action] {
    action = [db_path, out_dir, export_world, no_global] {
      study::StudyDb db(*db_path);
      study::StudyResultsOptions ropt;
      ropt.global_metrics = !*no_global;
      const study::ExportSummary summary =
          study::export_study(db, study::load_study_scenario(*export_world), *out_dir, ropt);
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
