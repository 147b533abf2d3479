// Subcommands of the `sngnn2d` tool. Each lives in its own cmd_<name>.cpp and registers itself
// on the CLI11 app; the callback stores the process exit code in `exit_code`, one of
// sngnn2d/base/exit_codes.hpp (0 done, 1 some inputs failed, 2 unusable options or input, 3 model
// file unusable, 4 failure while running). Each run function is flag handling around library
// calls: the logic lives in the libraries, where its tests are.
#pragma once

#include <CLI/CLI.hpp>

namespace sngnn2d::cli {

void registerInfer(CLI::App& app, int& exit_code);
void registerGraph(CLI::App& app, int& exit_code);
void registerInitModel(CLI::App& app, int& exit_code);
void registerInteractions(CLI::App& app, int& exit_code);
void registerImportAuthors(CLI::App& app, int& exit_code);
#ifdef SNGNN2D_HAVE_TRAINING
void registerGenerate(CLI::App& app, int& exit_code);
void registerBootstrap(CLI::App& app, int& exit_code);
void registerTrain(CLI::App& app, int& exit_code);
void registerEval(CLI::App& app, int& exit_code);
#endif
#ifdef SNGNN2D_HAVE_SIM
void registerNavsim(CLI::App& app, int& exit_code);
void registerNavsimReport(CLI::App& app, int& exit_code);
void registerSimSnapshots(CLI::App& app, int& exit_code);
#endif

}  // namespace sngnn2d::cli
