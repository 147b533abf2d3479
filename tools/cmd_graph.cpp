// `sngnn2d graph`: node and edge counts by type of each scene's graph, for inspection.
//
//   sngnn2d graph --scenes FILE.jsonl [--1d] [--graph-schema static|dynamic] [--model FILE]
//
// The geometry (grid size, area, feature scales, graph schema) is the default 2D one, the
// entity-only 1D graph with --1d, or the model's with --model (then a first line shows the
// model's header: kind, graph schema, widths). One block per scene on stdout.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::cli {
namespace {

struct GraphArgs {
  std::string scenes;
  std::string model;
  bool one_d = false;
  std::string graph_schema = "static";
};

int runGraph(const GraphArgs& args) {
  GraphGeometry geo;
  try {
    if (!args.model.empty()) {
      const ModelHeader h = loadModel(args.model).header;
      geo = graphGeometryOf(h);
      std::cout << "model '" << h.name << "' (" << h.version << "): kind " << toString(h.kind)
                << ", graph_schema " << describeGraphSchema(h.graph_schema) << ", gnn_widths";
      for (int w : h.gnn_widths) std::cout << " " << w;
      std::cout << ", trained " << (h.trained ? "true" : "false") << "\n";
    } else {
      geo.with_grid = !args.one_d;
      geo.schema = graphSchemaFromString(args.graph_schema);
    }
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d graph: " << e.what() << "\n";
    return kExitModelError;
  }
  std::vector<SocNav1Record> records;
  try {
    records = readSocNav1File(args.scenes);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d graph: " << e.what() << "\n";
    return kExitUsage;
  }
  const GraphBuilder builder(geo);
  int failed = 0;
  for (const SocNav1Record& rec : records) {
    const std::string error = rec.scene ? checkScene(*rec.scene).value_or("") : rec.error;
    if (!error.empty()) {
      std::cerr << args.scenes << ":" << rec.line_number << ": skipped: " << error << "\n";
      ++failed;
      continue;
    }
    const Graph g = builder.build(*rec.scene);
    std::cout << "scene " << rec.line_number << " '" << rec.scene->identifier
              << "': " << g.num_nodes << " nodes (grid " << g.grid_n * g.grid_n
              << ", room 1, human " << g.num_humans << ", object " << g.num_objects << ", wall "
              << g.num_walls << "), " << g.numEdges() << " edges, " << g.num_features
              << " features per node\n";
    for (int r = 0; r < static_cast<int>(g.relations.size()); ++r) {
      if (g.relations[r].numEdges() == 0) continue;
      std::cout << "  " << relationName(g.schema, r) << ": " << g.relations[r].numEdges() << "\n";
    }
  }
  return failed == 0 ? kExitOk : kExitSomeFailed;
}

}  // namespace

void registerGraph(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GraphArgs>();
  CLI::App* cmd = app.add_subcommand("graph", "Print node and edge counts by type per scene");
  cmd->add_option("--scenes", args->scenes, "Scenes, SocNav1 JSON lines")->required();
  cmd->add_flag("--1d", args->one_d, "The entity-only graph of SNGNN-1D (no grid)");
  cmd->add_option("--graph-schema", args->graph_schema,
                  "Node features without --model: static (21) or dynamic (23, human vx, vy too)")
      ->check(CLI::IsMember({"static", "dynamic", "1", "2"}));
  cmd->add_option("--model", args->model,
                  "Take the geometry and graph schema from this model file (and show its header)");
  cmd->callback([args, &exit_code] { exit_code = runGraph(*args); });
}

}  // namespace sngnn2d::cli
