// `sngnn2d generate`: random scenes drawn the way SocNav1 drew them (training/generator.hpp),
// written as SocNav1 JSON lines.
//
//   sngnn2d generate --count N --seed S --out FILE.jsonl [--start-index K]
//                    [--room-style spec|socnav1] [--motion [--standing-fraction F]
//                    [--speed-min V] [--speed-max V] [--direction-sigma R]]
//
// --motion gives the people velocities (training/generator.hpp, MotionOptions; docs/dynamics.md),
// written as SocNav1 "vx", "vy"; the scenes are otherwise those written without it. Without
// --motion the output is byte for byte what it was before motion existed.
// Writes scenes K, K + 1, ..., K + N - 1 of seed S, one JSON object a line, identifiers
// "gen-<S>-<index>", no score. Scene k of seed S is the same whatever --count and --start-index,
// so a large set can be written in pieces (--start-index 0 --count 1000, then --start-index 1000
// ...) and concatenated. Progress goes to stderr every two seconds, and a summary at the end.
// Exit code (base/exit_codes.hpp): 0 done; 2 unusable options (an overflowing index); 4 the
// file could not be written or a scene could not be drawn (with a message on stderr).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/training/generator.hpp"

namespace sngnn2d::cli {
namespace {

struct GenerateArgs {
  std::uint64_t count = 0;
  std::uint64_t seed = 0;
  std::uint64_t start_index = 0;
  std::string out;
  std::string room_style = "spec";
  bool motion = false;
  training::MotionOptions motion_options;
};

int runGenerate(const GenerateArgs& args) {
  using Clock = std::chrono::steady_clock;
  training::GeneratorOptions options;
  if (args.room_style == "socnav1") {  // the room mix SocNav1's published scenes show
    options.reject_plain_rectangles = true;
    options.subtract_probability = 0.1;
  }
  options.motion = args.motion_options;
  options.motion.enabled = args.motion;
  const auto start = Clock::now();
  auto last_report = start;
  const auto progress = [&](std::uint64_t written, std::uint64_t count) {
    const auto now = Clock::now();
    if (now - last_report < std::chrono::seconds(2)) return;
    last_report = now;
    const double seconds = std::chrono::duration<double>(now - start).count();
    std::cerr << "sngnn2d generate: " << written << "/" << count << " scenes ("
              << static_cast<int>(100.0 * static_cast<double>(written) / static_cast<double>(count))
              << "%), " << static_cast<long long>(static_cast<double>(written) / seconds)
              << " scenes/s\n";
  };
  try {
    training::writeSceneFile(args.out, args.seed, args.start_index, args.count, options, progress);
  } catch (const ConfigError& e) {
    std::cerr << "sngnn2d generate: " << e.what() << "\n";
    return kExitUsage;
  } catch (const FileError& e) {
    std::cerr << "sngnn2d generate: " << e.what() << "\n";
    return kExitRuntimeError;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::cerr << "sngnn2d generate: wrote " << args.count << " scenes (seed " << args.seed
            << ", indices [" << args.start_index << ", " << args.start_index + args.count
            << ")) to " << args.out << " in " << seconds << " s\n";
  return kExitOk;
}

}  // namespace

void registerGenerate(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Write random SocNav1-style scenes (SocNav1's generation strategy) as JSON lines");
  cmd->add_option("--count", args->count, "Number of scenes to write")->required();
  cmd->add_option("--seed", args->seed, "Seed of the scene set (scene k depends only on seed, k)")
      ->required();
  cmd->add_option("--out", args->out, "Output file (JSON lines; overwritten)")->required();
  cmd->add_option("--start-index", args->start_index,
                  "Index of the first scene written (default 0)");
  cmd->add_option("--room-style", args->room_style,
                  "spec: rooms as the strategy is written (subtract 1/2, unite 1/2); socnav1: "
                  "the mix SocNav1's rated scenes show (no bare rectangles, subtract 1/10)")
      ->check(CLI::IsMember({"spec", "socnav1"}));
  CLI::Option* motion =
      cmd->add_flag("--motion", args->motion,
                    "Give the people velocities (groups walk together, people at objects "
                    "stand; docs/dynamics.md)");
  const training::MotionOptions defaults;
  cmd->add_option("--standing-fraction", args->motion_options.standing_fraction,
                  "With --motion: probability that a free group stands (default " +
                      std::to_string(defaults.standing_fraction).substr(0, 3) + ")")
      ->needs(motion);
  cmd->add_option("--speed-min", args->motion_options.speed_min_mps,
                  "With --motion: lowest walking speed [m/s] (default 0.3)")
      ->needs(motion);
  cmd->add_option("--speed-max", args->motion_options.speed_max_mps,
                  "With --motion: highest walking speed [m/s] (default 1.5)")
      ->needs(motion);
  cmd->add_option("--direction-sigma", args->motion_options.direction_sigma_rad,
                  "With --motion: standard deviation of the walking direction around the "
                  "heading [rad] (default 0.3)")
      ->needs(motion);
  cmd->callback([args, &exit_code] {
    try {
      exit_code = runGenerate(*args);
    } catch (const std::exception& e) {
      std::cerr << "sngnn2d generate: " << e.what() << "\n";
      exit_code = kExitRuntimeError;
    }
  });
}

}  // namespace sngnn2d::cli
