// `sngnn2d init-model`: a model file with seeded random weights, for tests and as the starting
// point of training. The file's header says it is untrained, and `infer` warns when it loads one.
//
//   sngnn2d init-model --seed N --out FILE [--kind 2d|1d] [--hidden-widths 24,24,...]
//                      [--out-channels C] [--bases B] [--deconv-channels D]
//                      [--activation elu|leaky_relu|relu|tanh]
//                      [--graph-schema static|dynamic|paper]
//
// --graph-schema paper (3): the authors' graph (docs/conventions.md), 30 relations, their feature
// scales (positions / 5 m, the raw human count); the architecture is the options' as for the
// other schemas (default: ours, not the authors' widths; docs/training.md says why).
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d::cli {
namespace {

struct InitArgs {
  std::uint64_t seed = 0;
  std::string out;
  std::string kind = "2d";
  std::vector<int> hidden_widths = ArchitectureOptions{}.hidden_widths;
  int out_channels = ArchitectureOptions{}.gnn_out_channels;
  int bases = ArchitectureOptions{}.num_bases;
  int deconv_channels = ArchitectureOptions{}.deconv1_channels;
  std::string activation = "elu";
  std::string graph_schema = "static";
};

int runInit(const InitArgs& args) {
  try {
    ArchitectureOptions arch;
    arch.kind = modelKindFromString(args.kind);
    arch.schema = graphSchemaFromString(args.graph_schema);
    arch.hidden_widths = args.hidden_widths;
    arch.gnn_out_channels = args.out_channels;
    arch.num_bases = args.bases;
    arch.deconv1_channels = args.deconv_channels;
    arch.hidden_activation = activationFromString(args.activation);
    arch.gnn_output_activation = arch.hidden_activation;
    const Model m = initRandomModel(arch, args.seed);
    saveModel(m, args.out);
    std::cout << "wrote untrained " << toString(m.header.kind) << " model " << args.out << " (seed "
              << args.seed << ", graph schema " << describeGraphSchema(m.header.graph_schema)
              << ", widths";
    for (int w : m.header.gnn_widths) std::cout << " " << w;
    std::cout << ")\n";
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d init-model: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace

void registerInitModel(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InitArgs>();
  CLI::App* cmd =
      app.add_subcommand("init-model", "Write a model file with seeded random (untrained) weights");
  cmd->add_option("--seed", args->seed, "Seed of the weights")->required();
  cmd->add_option("--out", args->out, "Model file to write")->required();
  cmd->add_option("--kind", args->kind, "2d (map) or 1d (one score)")
      ->check(CLI::IsMember({"1d", "2d"}));
  cmd->add_option("--hidden-widths", args->hidden_widths,
                  "Widths of the hidden R-GCN layers (the input width is the schema's: 21 or 23)")
      ->delimiter(',');
  cmd->add_option("--out-channels", args->out_channels, "Channels C of the last R-GCN layer (2d)");
  cmd->add_option("--bases", args->bases, "Basis matrices per R-GCN layer");
  cmd->add_option("--deconv-channels", args->deconv_channels,
                  "Channels of the first transposed convolution (2d)");
  cmd->add_option("--activation", args->activation, "Hidden activation")
      ->check(CLI::IsMember({"elu", "leaky_relu", "relu", "tanh"}));
  cmd->add_option("--graph-schema", args->graph_schema,
                  "Graph the model reads: static (1, 21 features), dynamic (2, 23: human vx, vy "
                  "too) or paper (3, the authors' graph: 21 features, 30 relations)")
      ->check(CLI::IsMember({"static", "dynamic", "paper", "1", "2", "3"}));
  cmd->callback([args, &exit_code] { exit_code = runInit(*args); });
}

}  // namespace sngnn2d::cli
