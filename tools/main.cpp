// sngnn2d: the command-line tool. `sngnn2d --help` lists the subcommands; each has --help.
// Every subcommand exits with the codes of sngnn2d/base/exit_codes.hpp: 0 done, 1 some inputs
// failed, 2 unusable options or input, 3 model file unusable, 4 failure while running.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sngnn2d: human-aware navigation maps from graph neural networks (SNGNN-2D)"};
  app.require_subcommand(1);
  int exit_code = 0;
  sngnn2d::cli::registerInfer(app, exit_code);
  sngnn2d::cli::registerGraph(app, exit_code);
  sngnn2d::cli::registerInitModel(app, exit_code);
  sngnn2d::cli::registerInteractions(app, exit_code);
  sngnn2d::cli::registerImportAuthors(app, exit_code);
#ifdef SNGNN2D_HAVE_TRAINING
  sngnn2d::cli::registerGenerate(app, exit_code);
  sngnn2d::cli::registerBootstrap(app, exit_code);
  sngnn2d::cli::registerTrain(app, exit_code);
  sngnn2d::cli::registerEval(app, exit_code);
#endif
#ifdef SNGNN2D_HAVE_SIM
  sngnn2d::cli::registerNavsim(app, exit_code);
  sngnn2d::cli::registerNavsimReport(app, exit_code);
  sngnn2d::cli::registerSimSnapshots(app, exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); its own codes become ours: --help is success,
    // anything else is unusable options.
    return app.exit(e) == 0 ? sngnn2d::kExitOk : sngnn2d::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d: " << e.what() << "\n";
    return sngnn2d::kExitRuntimeError;
  }
  return exit_code;
}
