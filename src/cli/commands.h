// Subcommands of the orosim program. Each registers its options on a CLI11 subcommand and
// returns the function that runs it.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace orosim::cli {

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

Command addTemplateCommand(CLI::App& app);
Command addInspectCommand(CLI::App& app);
Command addSimulateCommand(CLI::App& app);
Command addAcousticsCommand(CLI::App& app);
Command addInverseCommand(CLI::App& app);
Command addPhantomCommand(CLI::App& app);
Command addMotionCommand(CLI::App& app);
Command addRegisterCommand(CLI::App& app);
Command addRunCommand(CLI::App& app);
Command addCompareCommand(CLI::App& app);

}  // namespace orosim::cli
