// `sngnn2d sim-snapshots`: robot-frame scenes of the simulator's social-force walkers, as SocNav1
// JSON lines with velocities (sim/snapshots.hpp; docs/dynamics.md, "Simulator snapshots"), for
// the dynamic bootstrap (`sngnn2d bootstrap --dynamic`).
//
//   sngnn2d sim-snapshots --out FILE.jsonl [--scenarios LIST] [--episodes N] [--seed S]
//                         [--first S] [--every S] [--duration S]
//
// Exit status (base/exit_codes.hpp): 0 done; 1 done, but some snapshots failed validation (each
// named on stderr, left out); 2 unusable options or the file cannot be written.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/snapshots.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::cli {
namespace {

struct SnapshotArgs {
  std::string out;
  sim::SnapshotSpec spec;
};

int runSnapshots(const SnapshotArgs& a) {
  const char* who = "sngnn2d sim-snapshots";
  std::vector<Scene> scenes;
  try {
    scenes = sim::walkerSnapshots(a.spec);
  } catch (const ConfigError& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return kExitUsage;
  }
  std::string text;
  std::size_t failed = 0;
  for (const Scene& s : scenes) {
    try {
      validateScene(s);
    } catch (const InvalidSceneError& e) {
      std::cerr << who << ": " << s.identifier << ": left out: " << e.what() << "\n";
      ++failed;
      continue;
    }
    text += toSocNav1(s);
    text += '\n';
  }
  try {
    writeFileAtomic(a.out, std::string_view(text));
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return kExitUsage;
  }
  std::cerr << who << ": " << scenes.size() - failed << " scenes written to " << a.out << "\n";
  return failed == 0 ? kExitOk : kExitSomeFailed;
}

}  // namespace

void registerSimSnapshots(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<SnapshotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim-snapshots",
      "Write robot-frame scenes of the simulator's walkers (SocNav1 JSON lines with velocities). "
      "Exit status: 0 done, 1 some scenes invalid, 2 unusable options or output");
  cmd->add_option("--out", a->out, "Output JSON-lines file")->required();
  cmd->add_option("--scenarios", a->spec.scenarios,
                  "Scenario types, comma-separated (default: all of navsim's)")
      ->delimiter(',');
  cmd->add_option("--episodes", a->spec.episodes, "Episodes per scenario type")
      ->capture_default_str();
  cmd->add_option("--seed", a->spec.seed, "Seed of episode 0; episode k uses seed + k")
      ->capture_default_str();
  cmd->add_option("--first", a->spec.first_s, "First snapshot [s]")->capture_default_str();
  cmd->add_option("--every", a->spec.every_s, "Snapshot period [s]")->capture_default_str();
  cmd->add_option("--duration", a->spec.duration_s, "Simulated time per episode [s]")
      ->capture_default_str();
  cmd->callback([a, &exit_code] { exit_code = runSnapshots(*a); });
}

}  // namespace sngnn2d::cli
