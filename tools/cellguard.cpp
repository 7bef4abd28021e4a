// The `cellguard` command: one executable, one subcommand per tool.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "control/build_info.hpp"
#include "control/robot_model.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/calibrate_command.hpp"
#include "tools/cli/demo_command.hpp"
#include "tools/cli/export_command.hpp"
#include "tools/cli/judge_command.hpp"
#include "tools/cli/model_commands.hpp"
#include "tools/cli/placement_command.hpp"
#include "tools/cli/plot_command.hpp"
#include "tools/cli/reload_command.hpp"
#include "tools/cli/replay_command.hpp"
#include "tools/cli/reset_command.hpp"
#include "tools/cli/sim_controller_command.hpp"
#include "tools/cli/simulate_command.hpp"
#include "tools/cli/spots_command.hpp"
#include "tools/cli/status_command.hpp"
#include "tools/cli/view_command.hpp"

namespace {

constexpr int kExitUsage = 2;

void print_version() {
  const auto& b = cellguard::build_info();
  std::printf("cellguard %s (commit %s)\n%s, %s\nflags: %s\n", b.version, b.git_commit, b.compiler,
              b.build_type, b.cxx_flags);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellguard: safety control of a robot cell with a distributed distance sensor"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    print_version();
    return std::string();
  });
  cellguard::tools::add_kinematics_command(app);
  cellguard::tools::add_field_command(app);
  cellguard::tools::add_calibrate_command(app);
  cellguard::tools::add_sim_controller_command(app);
  cellguard::tools::add_status_command(app);
  cellguard::tools::add_spots_command(app);
  cellguard::tools::add_reload_command(app);
  cellguard::tools::add_reset_command(app);
  cellguard::tools::add_simulate_command(app);
  cellguard::tools::add_export_command(app);
  cellguard::tools::add_plot_command(app);
  cellguard::tools::add_demo_command(app);
  cellguard::tools::add_replay_command(app);
  cellguard::tools::add_judge_command(app);
  cellguard::tools::add_placement_command(app);
  cellguard::tools::add_view_command(app);

  const auto commands = app.get_subcommands([](const CLI::App*) { return true; });
  const bool known = argc > 1 && std::any_of(commands.begin(), commands.end(),
                                             [&](const CLI::App* c) { return c->get_name() == argv[1]; });
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::string names;
    for (const CLI::App* command : commands) names += (names.empty() ? "" : ", ") + command->get_name();
    std::cerr << "cellguard: unknown command '" << argv[1] << "' (commands: " << names << ")\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion&) {
    return 0;
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // the subcommand has printed its message
  } catch (const CLI::ParseError& e) {
    std::cerr << "cellguard: " << e.what() << " (see --help)\n";
    return kExitUsage;
  } catch (const cellguard::tools::UsageError& e) {
    std::cerr << "cellguard: " << e.what() << "\n";
    return kExitUsage;
  } catch (const cellguard::config::ConfigError& e) {
    std::cerr << "cellguard: " << e.what() << "\n";
    return kExitUsage;
  } catch (const cellguard::control::ModelError& e) {
    std::cerr << "cellguard: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "cellguard: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
