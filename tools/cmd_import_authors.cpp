// `sngnn2d import-authors`: converts the authors' released SNGNN-2D checkpoint (gnns4hri/sngnn2d,
// GPL-3.0; scripts/fetch-authors-sngnn2d.sh fetches it) into this project's model file, of graph
// schema 3 (paper). No torch: authors_import.hpp reads the zip and the pickles itself.
//
//   sngnn2d import-authors --checkpoint SNGNN2D.tch --params SNGNN2D.prms --out FILE.model
//
// Exit codes (sngnn2d/base/exit_codes.hpp): 0 written, 3 a file is unusable (the message names
// the file, the entry and what was expected), 4 the output could not be written.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>

#include "authors_import.hpp"
#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d::cli {
namespace {

struct ImportArgs {
  std::string checkpoint;
  std::string params;
  std::string out;
};

int runImport(const ImportArgs& args) {
  Model model;
  try {
    model = authors::importAuthors(args.checkpoint, args.params);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d import-authors: " << e.what() << "\n";
    return kExitModelError;
  }
  try {
    saveModel(model, args.out);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d import-authors: " << e.what() << "\n";
    return kExitRuntimeError;
  }
  std::cout << "wrote " << args.out << ": graph schema "
            << describeGraphSchema(model.header.graph_schema) << ", " << model.header.num_relations
            << " relations, widths";
  for (int w : model.header.gnn_widths) std::cout << " " << w;
  std::cout << " (the authors' weights, GPL-3.0: do not ship)\n";
  return kExitOk;
}

}  // namespace

void registerImportAuthors(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import-authors",
      "Convert the authors' SNGNN2D.tch / SNGNN2D.prms into a model file (graph schema paper)");
  cmd->add_option("--checkpoint", args->checkpoint, "The authors' SNGNN2D.tch")->required();
  cmd->add_option("--params", args->params, "The authors' SNGNN2D.prms")->required();
  cmd->add_option("--out", args->out, "Model file to write")->required();
  cmd->callback([args, &exit_code] { exit_code = runImport(*args); });
}

}  // namespace sngnn2d::cli
