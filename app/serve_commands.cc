// `aplnav serve` (the study interface for real participants) and `aplnav study export`.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "app/commands.h"
#include "app/study_db.h"
#include "app/study_export.h"
#include "app/study_engines.h"
#include "app/study_server.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

struct ServeOptions {
  std::string world;
  std::string db = "study.db";
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string web_dir = std::string(APLNAV_SOURCE_DIR) + "/app/web";
  int iterations = 20;
  std::uint64_t seed = 1;
};

study::StudyServer* g_server = nullptr;  // for the signal handler only

extern "C" void stop_on_signal(int) {
  if (g_server) g_server->stop();
}

int run_serve(const ServeOptions& opt) {
  const World world = load_world(opt.world.empty() ? default_world_dir() : opt.world);
  study::StudyDb db(opt.db);
  study::ServerOptions sopt;
  sopt.web_dir = opt.web_dir;
  sopt.iterations = opt.iterations;
  sopt.seed = opt.seed;
  // the preview runs on the planner; the learning session and the query renderer are not wired in
  // yet, so the interaction phase answers 503
  study::PlannerPreview preview(world);
  study::StudyServer server(world, db, nullptr, &preview, sopt);
  const int port = server.bind(opt.host, opt.port);
  std::printf("aplnav serve: world %s, database %s, %zu participant(s) so far\n", world.name.c_str(),
              opt.db.c_str(), db.participants().size());
  std::printf("listening on http://%s:%d/\n", opt.host.c_str(), port);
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
  s->add_option("--iterations", serve->iterations, "Iteration budget of the interaction phase (1..20, default 20)");
  s->add_option("--seed", serve->seed, "Study seed; each participant's session seed derives from it and their id");
  s->add_option("--web", serve->web_dir, "Folder of the page's files (default: app/web of the source tree)");
  s->callback([serve, &action] { action = [serve] { return run_serve(*serve); }; });

  // study export
  auto db_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  CLI::App* study = app.add_subcommand("study", "Work with the database of a study run with aplnav serve");
  study->require_subcommand(1);
  CLI::App* e = study->add_subcommand("export", "Write participants, answers, questionnaires and rules as CSV "
                                                "and rules.yaml files");
  e->add_option("--db", *db_path, "The study database")->required()->check(CLI::ExistingFile);
  e->add_option("--out", *out_dir, "Folder to write into")->required();
  e->callback([db_path, out_dir, &action] {
    action = [db_path, out_dir] {
      study::StudyDb db(*db_path);
      const auto summary = study::export_study(db, *out_dir);
      std::printf("exported %d participant(s), %d answer(s) to %s\n", summary.participants, summary.answers,
                  out_dir->c_str());
      for (const std::string& f : summary.files) std::printf("  %s\n", f.c_str());
      return 0;
    };
  });
}

}  // namespace aplnav::app
