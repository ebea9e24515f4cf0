// orosim: speaker-specific biomechanical modelling of the oropharynx.
// Exit codes: 0 success, 2 bad input (the message names the file and what was expected),
// 1 failure while running (numerical or I/O).
#include <iostream>
#include <vector>

#include "src/cli/commands.h"
#include "src/core/error.h"
#include "src/core/log.h"

int main(int argc, char** argv) {
  CLI::App app{"orosim " OROSIM_VERSION
               " - speaker-specific biomechanical modelling of the mouth and throat: FE tongue, jaw and hyoid, "
               "registration to MRI, inverse simulation from tagged MRI, airway acoustics."};
  app.set_version_flag("--version", std::string("orosim ") + OROSIM_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // -v / -q may follow the subcommand
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "More log output (debug level)");
  app.add_flag("-q,--quiet", quiet, "Only errors");
  const std::vector<orosim::cli::Command> commands = {
      orosim::cli::addTemplateCommand(app),
      orosim::cli::addInspectCommand(app),
      orosim::cli::addSimulateCommand(app),
      orosim::cli::addAcousticsCommand(app),
      orosim::cli::addInverseCommand(app),
      orosim::cli::addPhantomCommand(app),
      orosim::cli::addMotionCommand(app),
      orosim::cli::addRegisterCommand(app),
      orosim::cli::addRunCommand(app),
      orosim::cli::addCompareCommand(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    orosim::core::setLogLevel(orosim::core::logLevelFromFlags(verbose, quiet));
    for (const orosim::cli::Command& c : commands)
      if (c.sub->parsed()) return c.run();
  } catch (const orosim::InputError& e) {
    std::cerr << "orosim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "orosim: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
