// aplnav: the testbed's command-line entry point.
#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "worlds/input_error.h"

int main(int argc, char** argv) {
  CLI::App app{"aplnav: a testbed for studies of how people specify robot behaviour. Traffic rules drawn\n"
               "on a facility map are revised by active preference learning (Wilde et al.), executed\n"
               "in MuJoCo and rendered offscreen."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every command and flag");
  aplnav::app::Action action;
  aplnav::app::add_world_commands(app, action);
  aplnav::app::add_plan_commands(app, action);
  aplnav::app::add_sim_commands(app, action);
  aplnav::app::add_render_commands(app, action);
  aplnav::app::add_teleop_commands(app, action);
  aplnav::app::add_learn_commands(app, action);
  aplnav::app::add_serve_commands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const aplnav::InputError& e) {
    std::fprintf(stderr, "aplnav: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aplnav: error: %s\n", e.what());
    return 2;
  }
}
