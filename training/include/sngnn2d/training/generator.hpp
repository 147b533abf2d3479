// Random social scenes drawn the way the SocNav1 dataset drew them, to bootstrap the 2D training
// set.
//
// The strategy (SocNav1's acquisition tool, sndg/WorldGenerator) works in SocNav1's screen frame:
// x right, y down, the robot at the origin facing screen-up, orientations clockwise from
// screen-up. The generator works in that frame (in metres) and converts the finished scene to the
// robot frame with the formulas of socnav1.hpp: x = -y_screen, y = -x_screen, yaw = -orientation.
//
// 1. Room. Three rectangles of full width min(10, |N(1.5, 2.5)| + 1.5) m (screen x) and full
//    height min(10, |N(3, 2.5)| + 4) m (screen y), each centred at a point drawn uniformly in
//    [-rect_offset_m, +rect_offset_m]^2. The room is the first rectangle, minus the second with
//    probability 1/2, united with the third with probability 1/2 (Boost.Geometry; both
//    probabilities are options). It is rejected when the result is not one simple valid polygon
//    without holes, is smaller than min_room_area_m2, or has a wall edge shorter than
//    min_wall_edge_m. The accepted room is
//    rotated by a uniform angle about its bounding-box centre (rotate_room) and its bounding-box
//    centre is put at (N(0, room_offset_sd_m), N(0, room_offset_sd_m)) from the robot, redrawn
//    until the robot's square (2 robot_half_size_m a side, at the origin) lies within the room.
// 2. Humans. n = int(|N(1, 4)|) mod 15, and when that is 0 a uniform pick of 0, 1 or 2. Each
//    human: with probability 1/3 at (N(0, 1.5), N(0, 1.5)) m, otherwise uniform in [-4, 4]^2 m,
//    with a uniform orientation; rejected until its footprint lies within the room and it keeps
//    its distances (min_entity_spacing_m, min_robot_clearance_m). n is drawn before the room; when
//    a human still does not fit after max_human_attempts tries, the room and every entity are
//    redrawn with the same n (up to max_layout_attempts layouts; the last keeps those that fit),
//    so the count distribution is exactly the one above.
// 3. Interactions. For each human, with probability 1/3 a partner human at a uniform distance in
//    [partner_min_m, partner_max_m] straight ahead, facing it (a human-human interaction listed
//    in both directions, as SocNav1 does); otherwise, with probability 1/2, an object at a uniform
//    distance in [object_min_m, object_max_m] straight ahead, facing the human (one human->object
//    interaction). Each try redraws the distance; after half the tries the human turns around
//    (SocNav1 does the same); after all tries the partner or object is given up.
// 4. Ids: humans and objects share one id space from 1 in creation order (a human, then its
//    partner or object, then the next human); the robot is 0.
// 5. Motion (our addition, off by default: GeneratorOptions::motion, MotionOptions): velocities
//    from a stream of their own, so the scene is otherwise the one drawn without motion.
//
// Reproducibility: scene `index` of `seed` depends only on (seed, index), never on how many
// scenes are drawn or from where. Its engine is std::mt19937_64 (fully specified by the C++
// standard) seeded with sceneSeed(seed, index); uniform and normal variates are computed here
// (53-bit uniforms, Box-Muller), not with std::*_distribution, whose output is
// implementation-defined. Bit-for-bit equality across platforms therefore also requires the same
// libm results for log, sqrt, sin and cos.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "sngnn2d/scene.hpp"

namespace sngnn2d::training {

/// Motion of the generated people (issue 14, docs/dynamics.md). Off by default: without it the
/// generator writes exactly the scenes it wrote before velocities existed. With it, scene k of a
/// seed has the same room, people, objects and interactions as without it, plus velocities drawn
/// from a separate stream (streamSeed(sceneSeed(seed, k), kMotionStream)):
///   - groups are the connected components of the human-human interactions (a lone human is a
///     group of one), taken in the order of their first human;
///   - a group any of whose members interacts with an object stands;
///   - otherwise the group stands with probability standing_fraction, else walks at a speed
///     uniform in [speed_min_mps, speed_max_mps] in the direction of its first human's heading
///     plus N(0, direction_sigma_rad); every member gets that velocity.
/// Every group draws the same three variates (standing, speed, direction noise) whether it uses
/// them or not, so one group's draws never depend on another's.
struct MotionOptions {
  bool enabled = false;
  /// Probability that a free group stands. Default 0.4 (issue 14: "40 % standing"): enough
  /// standing people that the dynamic set keeps teaching the static case.
  double standing_fraction = 0.4;
  /// Walking speed range [m/s]. Default 0.3..1.5: a slow stroll to a brisk walk (1.4 m/s is the
  /// usual preferred speed; the simulator's walkers use 1.0..1.3).
  double speed_min_mps = 0.3;
  double speed_max_mps = 1.5;
  /// Standard deviation of the walking direction around the first member's heading [rad].
  /// Default 0.3 (17 degrees): people mostly walk where they face, but not exactly.
  double direction_sigma_rad = 0.3;
};

/// The stream index of the motion draws: streamSeed(sceneSeed(seed, index), kMotionStream).
inline constexpr std::uint64_t kMotionStream = 1;

/// Parameters of the generator. The defaults reproduce the SocNav1 strategy described at the top
/// of this file; the values marked "our choice" are where that strategy is silent.
struct GeneratorOptions {
  // ---- Room -----------------------------------------------------------------------------------
  /// Each rectangle's centre is uniform in [-rect_offset_m, +rect_offset_m]^2 [m]. Our choice:
  /// SocNav1's translatePolygon is not published; 1.5 m keeps most pairs overlapping (few
  /// disjoint unions or split differences to redraw) while giving L, T and cross shapes.
  double rect_offset_m = 1.5;
  /// Probability of subtracting the second rectangle from the first, and of uniting the result
  /// with the third (SocNav1's code: 1/2 each). SocNav1's published rooms show few differences
  /// (5% of its 8-wall rooms are notches, 2% of its rooms have 6 walls): subtract_probability =
  /// 0.1 with reject_plain_rectangles = true reproduces its wall counts and areas (median
  /// 38 m^2 vs 39 m^2) more closely than the code's 1/2 (median 30 m^2).
  double subtract_probability = 0.5;
  double unite_probability = 0.5;
  /// Rotate the finished room by a uniform angle, as SocNav1's rooms are (our reading of its
  /// data: wall directions in train.jsonl are uniform modulo 90 degrees).
  bool rotate_room = true;
  /// Standard deviation of the room's bounding-box centre around the robot, per axis [m]
  /// (our choice, fitted to the spread of SocNav1's rooms around the robot).
  double room_offset_sd_m = 1.4;
  /// Smallest accepted room area [m^2] (our choice; SocNav1's smallest is about 2.5 m^2).
  double min_room_area_m2 = 2.0;
  /// Shortest accepted wall edge [m]: shorter edges are slivers of the Boolean operations.
  double min_wall_edge_m = 0.05;
  /// Emulate a quirk of SocNav1's tool: it discarded every room on which neither Boolean
  /// operation was applied (a bare rectangle), which is why SocNav1 has few 4-wall rooms.
  /// Off by default: the strategy as specified keeps them.
  bool reject_plain_rectangles = false;
  /// The robot's footprint: a square of side 2 * robot_half_size_m at the origin [m].
  double robot_half_size_m = 0.25;

  // ---- Entities -------------------------------------------------------------------------------
  /// Human footprint: a rectangle this wide (shoulder to shoulder) [m] (SocNav1: 60 cm) ...
  double human_width_m = 0.6;
  /// ... and this deep along the heading [m] (SocNav1: 30 cm).
  double human_depth_m = 0.3;
  /// Object footprint: a square this wide [m] (SocNav1: 40 cm).
  double object_size_m = 0.4;
  /// Minimum distance between the centres of any two entities (humans and objects) [m]
  /// (our choice; SocNav1 did not enforce one).
  double min_entity_spacing_m = 0.4;
  /// Minimum distance from an entity's centre to the robot's square [m] (our choice).
  double min_robot_clearance_m = 0.4;
  /// Probability that a human gets an interacting partner human.
  double partner_probability = 1.0 / 3.0;
  /// Probability that a human without a partner gets an interacting object.
  double object_probability = 0.5;
  /// Partner distance straight ahead of the human [m] (SocNav1: 50..349 cm).
  double partner_min_m = 0.5;
  double partner_max_m = 3.5;
  /// Object distance straight ahead of the human [m] (SocNav1: 50..299 cm).
  double object_min_m = 0.5;
  double object_max_m = 3.0;

  // ---- Bounded retries ------------------------------------------------------------------------
  /// Rooms drawn before giving up a layout attempt.
  int max_room_attempts = 1000;
  /// Placements of the room around the robot before the room is redrawn.
  int max_room_placement_attempts = 50;
  /// Positions tried for one human before the whole layout (room and humans) is redrawn.
  int max_human_attempts = 300;
  /// Layouts (room plus humans) tried before humans that do not fit are dropped.
  int max_layout_attempts = 20;
  /// Distances tried for one partner or object before it is given up.
  int max_partner_attempts = 40;

  // ---- Motion (not part of SocNav1's strategy) -----------------------------------------------
  /// Velocities of the people; off by default (see MotionOptions).
  MotionOptions motion;
};

/// What happened while drawing one scene; the statistics tests read it.
struct GenerationInfo {
  int drawn_humans = 0;        ///< n drawn from the count distribution (before any drop)
  int primary_humans = 0;      ///< humans placed from that count (drawn_humans - dropped)
  int partners_requested = 0;  ///< humans whose partner draw came up
  int partners_placed = 0;     ///< partners that fitted
  int objects_requested = 0;   ///< humans whose object draw came up
  int objects_placed = 0;      ///< objects that fitted
  int rooms_drawn = 0;         ///< rooms drawn, rejected ones included
  int layouts_drawn = 0;       ///< layouts (room plus primary humans) drawn
  double room_area_m2 = 0.0;   ///< area of the accepted room [m^2]
  /// Which Boolean operations made the room.
  bool room_subtracted = false;
  bool room_united = false;
};

/// A scene and how it was drawn.
struct GeneratedScene {
  Scene scene;
  GenerationInfo info;
};

/// The seed of scene `index`'s std::mt19937_64: splitmix64(splitmix64(seed) ^ index).
std::uint64_t sceneSeed(std::uint64_t seed, std::uint64_t index);

/// Checks options once.
/// @throws ConfigError naming the field and the value when an option is not usable (non-finite
///         or negative sizes, probabilities outside [0, 1], min above max, retries below 1;
///         motion: standing_fraction outside [0, 1], speeds not > 0 or min above max or above
///         SceneLimits' 20 m/s, a negative direction sigma).
void validateGeneratorOptions(const GeneratorOptions& options);

/// Draws scene `index` of `seed` in the robot frame (metres, radians; see the top of this file),
/// with identifier "gen-<seed>-<index>" and no score, plus how it was drawn. The same (seed,
/// index, options) always give the same scene. The scene passes validateScene with default
/// limits.
/// @throws ConfigError when `options` are not usable (see validateGeneratorOptions).
/// @throws std::runtime_error when no room could be drawn in max_room_attempts tries (only with
///         options that make rooms nearly impossible).
/// @throws InvalidSceneError if the scene fails validateScene; never expected (the result is
///         validated as a last defence against a bug here).
GeneratedScene generateSceneWithInfo(std::uint64_t seed, std::uint64_t index,
                                     const GeneratorOptions& options = {});

/// generateSceneWithInfo without the info. Same guarantees, same exceptions.
Scene generateScene(std::uint64_t seed, std::uint64_t index, const GeneratorOptions& options = {});

/// Scenes start_index, start_index + 1, ..., start_index + count - 1 of `seed`; element i equals
/// generateScene(seed, start_index + i, options). Same exceptions as generateScene.
std::vector<Scene> generateScenes(std::uint64_t seed, std::uint64_t start_index, std::size_t count,
                                  const GeneratorOptions& options = {});

/// Called by writeSceneFile after each scene: scenes written so far, scenes to write.
using SceneFileProgress = std::function<void(std::uint64_t written, std::uint64_t count)>;

/// Writes scenes start_index, ..., start_index + count - 1 of `seed` to `path` (overwritten) as
/// SocNav1 JSON lines, one scene a line (toSocNav1: identifier "gen-<seed>-<index>", no score):
/// the file `sngnn2d generate` writes. Scene k is the same whatever start_index and count, so
/// files written in pieces concatenate to the whole.
/// @throws ConfigError when start_index + count overflows the index or `options` are unusable;
///         FileError naming `path` when it cannot be written (the file may then be partial);
///         as generateScene otherwise.
void writeSceneFile(const std::filesystem::path& path, std::uint64_t seed,
                    std::uint64_t start_index, std::uint64_t count,
                    const GeneratorOptions& options = {}, const SceneFileProgress& progress = {});

}  // namespace sngnn2d::training
