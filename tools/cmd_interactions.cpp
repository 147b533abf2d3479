// `sngnn2d interactions`: precision and recall of the interaction detector (interactions.hpp)
// against the labelled interactions of SocNav1 JSON lines, as undirected pairs, human-human and
// human-object separately (docs/engine.md, "Interactions from positions").
//
//   sngnn2d interactions --data FILE.jsonl [--hide-headings] [--heading-noise-deg SD [--seed N]]
//                        [--json] [detector thresholds]
//
// Each scene's interactions are detected from its humans and objects (its own interactions are
// the labels, never an input). --hide-headings drops the yaws, as a people_msgs tracker gives
// people; --heading-noise-deg adds Gaussian noise to them instead (guessed headings). The
// thresholds default to InteractionParams'; angles are given in degrees.
// Exit status (base/exit_codes.hpp): 0 done; 1 done, but some lines did not parse or validate
// (each named, left out); 2 the file cannot be read or an option is unusable.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/interactions.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::cli {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

struct InteractionsArgs {
  std::string data;
  bool hide_headings = false;
  bool json = false;
  double heading_noise_deg = 0.0;
  std::uint64_t seed = 1;
  bool no_walking_groups = false;
  bool no_one_focus = false;
  InteractionParams params;
  // Angles as the command line takes them [deg].
  double max_facing_error_deg = InteractionParams{}.max_facing_error_rad / kDegree;
  double object_max_facing_error_deg = InteractionParams{}.object_max_facing_error_rad / kDegree;
};

nlohmann::json countsJson(const PairCounts& c) {
  // NaN (nothing detected or labelled) becomes null.
  auto number = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
  return {{"labelled", c.labelled()},
          {"detected", c.detected()},
          {"true_positives", c.true_positives},
          {"false_positives", c.false_positives},
          {"false_negatives", c.false_negatives},
          {"precision", number(c.precision())},
          {"recall", number(c.recall())},
          {"f1", number(c.f1())}};
}

nlohmann::json paramsJson(const InteractionParams& p) {
  return {{"use_headings", p.use_headings},
          {"still_max_speed_mps", p.still_max_speed_mps},
          {"max_facing_error_deg", p.max_facing_error_rad / kDegree},
          {"max_centre_distance_m", p.max_centre_distance_m},
          {"max_radius_ratio", p.max_radius_ratio},
          {"max_centre_offset", p.max_centre_offset},
          {"proximity_min_distance_m", p.proximity_min_distance_m},
          {"proximity_max_distance_m", p.proximity_max_distance_m},
          {"walking_groups", p.walking_groups},
          {"walking_max_distance_m", p.walking_max_distance_m},
          {"walking_max_speed_difference_mps", p.walking_max_speed_difference_mps},
          {"object_max_distance_m", p.object_max_distance_m},
          {"object_max_facing_error_deg", p.object_max_facing_error_rad / kDegree},
          {"object_proximity_max_distance_m", p.object_proximity_max_distance_m},
          {"one_focus_per_person", p.one_focus_per_person}};
}

void printRow(const char* kind, const PairCounts& c) {
  std::cout << std::left << std::setw(14) << kind << std::right << std::setw(9) << c.labelled()
            << std::setw(10) << c.detected() << std::setw(9) << c.true_positives << std::fixed
            << std::setprecision(3) << std::setw(11) << c.precision() << std::setw(8) << c.recall()
            << std::setw(8) << c.f1() << "\n";
}

int runInteractions(InteractionsArgs& a) {
  InteractionParams params = a.params;
  params.use_headings = !a.hide_headings;
  params.walking_groups = !a.no_walking_groups;
  params.one_focus_per_person = !a.no_one_focus;
  params.max_facing_error_rad = a.max_facing_error_deg * kDegree;
  params.object_max_facing_error_rad = a.object_max_facing_error_deg * kDegree;
  try {
    params.validate();
  } catch (const ConfigError& e) {
    std::cerr << "sngnn2d interactions: " << e.what()
              << " (the command line takes the angles in degrees)\n";
    return kExitUsage;
  }
  if (!std::isfinite(a.heading_noise_deg) || a.heading_noise_deg < 0.0) {
    std::cerr << "sngnn2d interactions: --heading-noise-deg must be finite and >= 0\n";
    return kExitUsage;
  }
  if (a.hide_headings && a.heading_noise_deg > 0.0) {
    std::cerr << "sngnn2d interactions: --heading-noise-deg needs headings (not with "
                 "--hide-headings)\n";
    return kExitUsage;
  }
  std::vector<SocNav1Record> records;
  try {
    records = readSocNav1File(a.data);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d interactions: " << e.what() << "\n";
    return kExitUsage;
  }
  Rng rng(a.seed);
  InteractionScores total;
  std::size_t scenes = 0, skipped = 0;
  for (const SocNav1Record& rec : records) {
    const std::string error = rec.scene ? checkScene(*rec.scene).value_or("") : rec.error;
    if (!error.empty()) {
      std::cerr << a.data << ":" << rec.line_number << ": skipped: " << error << "\n";
      ++skipped;
      continue;
    }
    std::vector<PersonObservation> people = observePeople(*rec.scene, params.use_headings);
    if (a.heading_noise_deg > 0.0) {
      for (PersonObservation& p : people) *p.yaw += rng.normal(0.0, a.heading_noise_deg * kDegree);
    }
    total += scoreInteractions(*rec.scene, detectInteractions(people, rec.scene->objects, params));
    ++scenes;
  }
  const char* headings = a.hide_headings ? "hidden" : "given";
  if (a.json) {
    nlohmann::json out = {{"data", a.data},
                          {"scenes", scenes},
                          {"skipped", skipped},
                          {"headings", headings},
                          {"heading_noise_deg", a.heading_noise_deg},
                          {"human_human", countsJson(total.human_human)},
                          {"human_object", countsJson(total.human_object)},
                          {"params", paramsJson(params)}};
    if (a.heading_noise_deg > 0.0) out["seed"] = a.seed;
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << a.data << ": " << scenes << " scenes, headings " << headings;
    if (a.heading_noise_deg > 0.0) {
      std::cout << " with " << a.heading_noise_deg << " deg noise (seed " << a.seed << ")";
    }
    std::cout << "; undirected pairs\n";
    std::cout << "kind           labelled  detected  correct  precision  recall      F1\n";
    printRow("human-human", total.human_human);
    printRow("human-object", total.human_object);
  }
  return skipped == 0 ? kExitOk : kExitSomeFailed;
}

}  // namespace

void registerInteractions(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<InteractionsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "interactions",
      "Precision and recall of the interaction detector against SocNav1's labelled interactions. "
      "Exit status: 0 done, 1 some lines skipped, 2 unreadable data or unusable options");
  cmd->add_option("--data", a->data, "SocNav1 JSON lines (their links are the labels)")->required();
  cmd->add_flag("--hide-headings", a->hide_headings,
                "Detect from positions and velocities only (people_msgs has no orientation)");
  cmd->add_option("--heading-noise-deg", a->heading_noise_deg,
                  "Add Gaussian noise of this standard deviation to the headings [deg]");
  cmd->add_option("--seed", a->seed, "Seed of the heading noise");
  cmd->add_flag("--json", a->json, "Print a JSON object instead of a table");
  InteractionParams& p = a->params;
  const char* group = "Detector thresholds (defaults: InteractionParams)";
  cmd->add_option("--still-max-speed", p.still_max_speed_mps, "Still below this speed [m/s]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--max-facing-error-deg", a->max_facing_error_deg,
                  "F-formation: heading to o-space centre [deg]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--max-centre-distance", p.max_centre_distance_m,
                  "F-formation: member to o-space centre [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--max-radius-ratio", p.max_radius_ratio,
                  "F-formation: member radius over mean radius")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--max-centre-offset", p.max_centre_offset,
                  "F-formation: centre to centroid over mean radius")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--proximity-min-distance", p.proximity_min_distance_m,
                  "No heading: nearest member at least [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--proximity-max-distance", p.proximity_max_distance_m,
                  "No heading: nearest member at most [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_flag("--no-walking-groups", a->no_walking_groups, "Moving people are always alone")
      ->group(group);
  cmd->add_option("--walking-max-distance", p.walking_max_distance_m, "Walking group: distance [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--walking-max-speed-difference", p.walking_max_speed_difference_mps,
                  "Walking group: velocity difference [m/s]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--object-max-distance", p.object_max_distance_m, "Object use: distance [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--object-max-facing-error-deg", a->object_max_facing_error_deg,
                  "Object use: heading to object [deg]")
      ->group(group)
      ->capture_default_str();
  cmd->add_option("--object-proximity-max-distance", p.object_proximity_max_distance_m,
                  "Object use without heading: distance [m]")
      ->group(group)
      ->capture_default_str();
  cmd->add_flag("--no-one-focus", a->no_one_focus,
                "Group members may also use objects (one_focus_per_person = false)")
      ->group(group);
  cmd->callback([a, &exit_code] { exit_code = runInteractions(*a); });
}

}  // namespace sngnn2d::cli
