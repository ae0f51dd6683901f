// `aplnav compare`: query policies x learner models x simulated user models x seeds in one command
// (learning/compare.h), with the tables and plots that compare them.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "app/commands.h"
#include "app/flags.h"
#include "learning/compare.h"
#include "learning/name_list.h"
#include "learning/policy.h"
#include "learning/shards.h"
#include "learning/users.h"
#include "worlds/errors.h"

namespace aplnav::app {
namespace {

// "a,b,c" as a list; empty parts refused.
std::vector<std::string> split_list(const std::string& text, const char* flag) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, ',')) {
    if (part.empty()) throw InputError(std::string(flag) + " " + text + ": an empty name in the list");
    out.push_back(part);
  }
  if (out.empty()) throw InputError(std::string(flag) + ": give at least one name");
  return out;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

struct CompareFlags {
  ScenarioFlags scenario;
  SessionFlags session;
  // the default grid (learning::default_compare_options): every policy, both learners, three users
  std::string policies = join(learning::default_compare_options().policies);
  std::string learners = join(learning::default_compare_options().learners);
  std::string users = join(learning::default_compare_options().users);
  int participants = 31;
  int seeds = 1;
  double beta = learning::default_compare_options().beta;
  int diagnostics = 8;
  std::string reference;
  int jobs = 2;
  std::string out;
  bool global = false;
  bool no_plots = false;
  bool resume = false;
  std::string shard;  // "I/N"
};

struct CompareMergeFlags {
  std::string out;
  std::vector<std::string> shards;
  int jobs = 2;
  bool no_plots = false;
};

void print_outputs(const learning::CompareResult& r, const std::string& out, bool plots) {
  std::printf("\n%s\n", r.table.c_str());
  std::printf("wrote %s/long.csv, %s/arms.csv, %s/table.txt, %s/logs/, %s/rules/\n", out.c_str(), out.c_str(),
              out.c_str(), out.c_str(), out.c_str());
  if (plots) {
    if (r.plotted) std::printf("plots: %s/plots/*.png\n", out.c_str());
    else std::printf("plots: not drawn: %s\n", r.plot_note.c_str());
  }
}

int run_compare_merge(const CompareMergeFlags& f) {
  const learning::CompareResult r = learning::merge_compare(f.out, f.shards, f.jobs, !f.no_plots);
  std::printf("merged %zu shard(s), %zu sessions\n", f.shards.size(), r.runs.size());
  print_outputs(r, f.out, !f.no_plots);
  return 0;
}

int run_compare_command(const CompareFlags& f) {
  if (f.out.empty()) throw InputError("aplnav compare: --out DIR is required (the folder for the comparison's files)");
  learning::CompareOptions o;
  o.policies = split_list(f.policies, "--policies");
  o.learners = split_list(f.learners, "--learners");
  o.users = split_list(f.users, "--users");
  // the session flags checked as for one session (the arms' policies and learners are checked by
  // compare_arms); the bayes learner's settings only when a bayes arm is asked for
  SessionFlags sf = f.session;
  sf.policy = "minvertex";
  sf.learner = "feasible";
  for (const std::string& l : o.learners) {
    if (l == "bayes") sf.learner = "bayes";
  }
  o.session = session_options(sf);
  if (f.diagnostics < 1) throw InputError("--diagnostics " + std::to_string(f.diagnostics) + ": give at least 1 sample");
  o.session.diagnostics = f.diagnostics;
  o.world_path = f.scenario.world;
  o.lattice = scenario_options(f.scenario).lattice;
  o.eps = f.scenario.eps;
  o.participants = f.participants;
  o.seeds = f.seeds;
  o.seed = f.session.seed;
  o.beta = f.beta;
  o.reference = f.reference;
  o.jobs = f.jobs;
  o.out_dir = f.out;
  o.global_metrics = f.global;
  o.plots = !f.no_plots;
  o.resume = f.resume;
  if (!f.shard.empty()) o.shard = learning::parse_shard(f.shard, "--shard");
  const learning::CompareResult r = learning::run_compare(o, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  if (!o.shard.whole()) {
    std::printf("\nshard %s: %zu sessions; wrote %s/arms.csv, %s/shard.json, %s/logs/, %s/rules/\n"
                "merge the shards with: aplnav compare merge OUT SHARD_DIR...\n",
                o.shard.name().c_str(), r.runs.size(), f.out.c_str(), f.out.c_str(), f.out.c_str(), f.out.c_str());
    return 0;
  }
  print_outputs(r, f.out, o.plots);
  return 0;
}

}  // namespace

void add_compare_commands(CLI::App& app, Action& action) {
  auto cf = std::make_shared<CompareFlags>();
  CLI::App* c = app.add_subcommand("compare", "Compare query policies, learner models and simulated users on the same "
                                              "simulated participants: long CSV, table with paired tests, plots");
  ScenarioFlagSet set;
  set.rules = false;    // every participant draws their own
  set.session = false;
  add_scenario_flags(c, cf->scenario, set);
  add_session_flags(c, cf->session, "Query budget per session", "Seed of the first study (seeds S, S+1, ...)",
                    /*one_method=*/false);
  c->add_option("--policies", cf->policies,
                "Query policies, comma-separated (" + learning::name_list(learning::policy_names()) + ")")
      ->capture_default_str();
  c->add_option("--learners", cf->learners, "Learner models, comma-separated (feasible, bayes)")->capture_default_str();
  c->add_option("--users", cf->users,
                "Simulated participants, comma-separated (" + learning::name_list(learning::simulated_user_names()) + ")")
      ->capture_default_str();
  c->add_option("--participants", cf->participants, "Participants per seed")->capture_default_str();
  c->add_option("--seeds", cf->seeds, "Studies (seeds) per arm")->capture_default_str();
  c->add_option("--beta", cf->beta, "Rationality of noisy users [1/s]")->capture_default_str();
  c->add_option("--diagnostics", cf->diagnostics, "Sample weights for the distinct paths left, per iteration")
      ->capture_default_str();
  c->add_option("--reference", cf->reference, "The method the others are tested against on the same user, policy/learner "
                                              "(default: the first)");
  c->add_option("--jobs", cf->jobs, "Sessions run in parallel")->capture_default_str();
  c->add_option("--out", cf->out, "Folder for long.csv, arms.csv, table.txt, plots/, logs/ and rules/ (required)");
  c->add_flag("--global", cf->global, "Also compute the global time ratio (one search per vertex, slow)");
  c->add_flag("--no-plots", cf->no_plots, "Do not write or draw the plots");
  c->add_flag("--resume", cf->resume, "Continue the sessions in --out: ended ones are read, cut ones resumed");
  c->add_option("--shard", cf->shard, "Run only shard I of N (I/N, 0 <= I < N): session k of the grid (seed, "
                                      "participant, arm order) when k mod N = I; merge with aplnav compare merge");
  auto mf = std::make_shared<CompareMergeFlags>();
  CLI::App* m = c->add_subcommand("merge", "Merge the folders of aplnav compare --shard I/N into the whole "
                                           "comparison's files (the same as one machine's run)");
  m->add_option("out", mf->out, "Folder for the merged comparison")->required();
  m->add_option("shards", mf->shards, "The shards' folders")->required();
  m->add_option("--jobs", mf->jobs, "Threads reading the logs back")->capture_default_str();
  m->add_flag("--no-plots", mf->no_plots, "Do not write or draw the plots");
  m->callback([mf, &action] { action = [mf] { return run_compare_merge(*mf); }; });
  c->require_subcommand(0, 1);
  c->callback([cf, c, &action] {
    if (c->get_subcommands().empty()) action = [cf] { return run_compare_command(*cf); };
  });
}

}  // namespace aplnav::app
