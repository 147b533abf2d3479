// Interactions from positions: who talks with whom and who uses which object, found from where
// people stand (and, when known, where they face and how they move) instead of being given.
//
// A ROS 2 tracker publishes people with a position and a velocity, no heading and no
// interactions (people_msgs); the engine's scenes want both. This detector fills the
// interactions in; docs/engine.md ("Interactions from positions") describes the method, the
// reasons for each default and its precision and recall on SocNav1.
//
// Method, in short (robot frame, metres, radians):
// - A person is *still* below InteractionParams::still_max_speed_mps, otherwise *moving*.
// - Still people form F-formations (Kendon's conversational groups), found by GCFF-style o-space
//   voting with a stride fitted to each group: each member with a heading h at p votes for
//   p + r h, and the centre c and stride r of a candidate group are the least-squares fit of the
//   votes (pulled slightly towards the members). The group holds when every member with a
//   heading faces c within max_facing_error_rad, every member stands within
//   max_centre_distance_m of c and at about the same distance as the others
//   (max_radius_ratio), and c lies near the members' centroid (max_centre_offset: the members
//   stand around the o-space, not on one side of it). Candidates are seeded from every pair,
//   grown with whoever else fits the centre, and taken greedily, largest and best-fitting first,
//   so the groups are a partition.
// - A still person without a heading has only a position to go by: it joins a group only when
//   its nearest entity (still human or object) is a member, within proximity_*_distance_m; two
//   such people form a pair when each is the other's nearest entity.
// - Moving people are never in a conversation; two moving people within walking_max_distance_m
//   whose velocities differ by at most walking_max_speed_difference_mps walk together (a walking
//   group, Moussaid et al. 2010), and such links are chained into groups.
// - A still person uses the one object it faces most directly within
//   object_max_facing_error_rad and object_max_distance_m; without a heading, the object that is
//   its nearest entity when it is also the object's nearest still human, within
//   object_proximity_max_distance_m. With one_focus_per_person, a group member uses an object
//   only by leaving its group, when it faces the object better than the group's centre.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "sngnn2d/scene.hpp"

namespace sngnn2d {

/// A person as a tracker reports them: the heading only when it is known.
struct PersonObservation {
  EntityId id = 0;
  double x = 0.0;             ///< [m] robot frame
  double y = 0.0;             ///< [m]
  std::optional<double> yaw;  ///< [rad] heading; empty when unknown (people_msgs has none)
  double vx = 0.0;            ///< [m/s] velocity, robot frame
  double vy = 0.0;            ///< [m/s]
};

/// The detector's thresholds. Checked once by validate(). The values measured on SocNav1 were
/// chosen on its train split only, as the best mean F1 (human-human and human-object) with 10 deg
/// of Gaussian noise on the headings (SocNav1 draws partners facing each other exactly, which no
/// tracker reports); docs/engine.md has the sweep and the dev figures. Each comment says why the
/// value is also sensible beyond that data set.
struct InteractionParams {
  /// Use the scene's human yaws as headings (the Scene overloads only). false: positions and
  /// velocities only, as a people_msgs tracker gives them.
  bool use_headings = true;

  /// Below this speed a person is still [m/s]. Default 0.3 m/s: a slow shuffle; trackers report
  /// standing people with 0.05-0.2 m/s of jitter, people walk at 0.8-1.5 m/s. (SocNav1 has no
  /// velocities: not measured.) Must be >= 0.
  double still_max_speed_mps = 0.3;

  // ---- F-formations of still people --------------------------------------------------------

  /// Largest angle between a member's heading and the direction to the o-space centre [rad].
  /// Default 25 deg: two and a half standard deviations of a 10 deg heading error; chance
  /// alignments of unrelated people are mostly removed by the o-space fit (max_centre_offset,
  /// max_radius_ratio), not by this angle. Train sweep of 20-35 deg: best, all within 0.003 F1.
  /// Must be in (0, pi).
  double max_facing_error_rad = 0.4363323129985824;  // 25 deg
  /// Farthest a member may stand from the o-space centre [m]. Default 1.8 m: two people facing
  /// each other up to 3.6 m apart, Hall's outer limit of social distance; SocNav1 labels pairs up
  /// to 3.5 m apart (train sweep: best of 1.4-2.2 m). Must be > 0.
  double max_centre_distance_m = 1.8;
  /// Largest ratio between a member's distance to the centre and the group's mean distance (and
  /// its inverse). Default 1.25: members stand on a ring around the o-space. SocNav1 has no
  /// groups of three or more, and on its pairs 1.05-1.1 score up to 0.011 F1 better, but with 1.1
  /// only 56 % of rings of three with 10 deg of heading noise are found, with 1.25 97 % (rings of
  /// four to six: 99.7 %; tests/engine/test_interactions.cpp checks it). Must be >= 1.
  double max_radius_ratio = 1.25;
  /// Largest distance between the o-space centre and the members' centroid, as a fraction of the
  /// mean member-centre distance. Default 0.25: a face-to-face pair or an even ring has its centre
  /// at the centroid (0); an L-shaped pair has 0.71 and is refused (SocNav1 labels none), as are
  /// two unrelated people whose headings merely cross beside them. Train sweep: best of
  /// 0.1-0.5. Must be >= 0.
  double max_centre_offset = 0.25;

  // ---- Still people without a heading (positions only) -------------------------------------

  /// Closest two people without headings may stand and still be a group [m]. Default 0.2 m:
  /// closer than two bodies side by side, which tracks of two talking people hardly are; SocNav1
  /// places unrelated people on top of each other (train sweep of 0-0.5 m: best). Must be >= 0 and
  /// <= proximity_max_distance_m.
  double proximity_min_distance_m = 0.2;
  /// Farthest a person without a heading may stand from its nearest group member [m]. Default
  /// 3.0 m: within Hall's social distance (up to 3.6 m); on train 3.5 m scored 0.007 F1 more,
  /// not worth the extra false pairs of a crowded real room. Must be > 0.
  double proximity_max_distance_m = 3.0;

  // ---- Walking groups (SocNav1 has no velocities: not measured) ----------------------------

  /// Moving people are chained into walking groups (false: moving people are always alone).
  bool walking_groups = true;
  /// Farthest two people walking together are apart [m]. Default 1.5 m: walking pairs keep
  /// 0.7-1 m abreast (Moussaid et al. 2010) and fall behind each other by up to about a step.
  /// Must be > 0.
  double walking_max_distance_m = 1.5;
  /// Largest difference of two walkers' velocity vectors [m/s]. Default 0.3 m/s: at 1.2 m/s that
  /// is 14 deg of direction or a quarter of the speed; strangers crossing or overtaking differ
  /// more. Must be >= 0.
  double walking_max_speed_difference_mps = 0.3;

  // ---- Human-object interactions -----------------------------------------------------------

  /// Farthest a still person may stand from an object it faces [m]. Default 3.0 m: a screen or a
  /// shelf is used from a few steps away; SocNav1 labels uses up to 3.4 m away, but the train
  /// sweep (2.5-4 m) put 3.0 m first. Must be > 0.
  double object_max_distance_m = 3.0;
  /// Largest angle between a still person's heading and the direction to the object [rad].
  /// Default 25 deg: 2.5 standard deviations of a 10 deg heading error (train sweep 10-30 deg:
  /// best). Must be in (0, pi).
  double object_max_facing_error_rad = 0.4363323129985824;  // 25 deg
  /// Farthest an object may be from a still person without a heading that uses it [m]. Default
  /// 3.0 m, as proximity_max_distance_m (train sweep: 3.5 m 0.001 F1 more). Must be > 0.
  double object_proximity_max_distance_m = 3.0;

  /// One focus of attention per still person: a member of a conversation group who faces an
  /// object better than the group's o-space (smaller misfit, the angle over its limit) uses the
  /// object and leaves the group; the others do not also use objects. Default true: a person
  /// attends to the people it talks with or to the thing it uses (Kendon's transactional
  /// segment points one way); false: a group member may use an object too.
  bool one_focus_per_person = true;

  /// @throws ConfigError naming the field when a value is out of the range its comment gives.
  void validate() const;
};

/// The people of a scene as observations: positions and velocities, and the yaws as headings
/// when with_headings (else every yaw is empty). In the order of scene.humans.
std::vector<PersonObservation> observePeople(const Scene& scene, bool with_headings);

/// Groups of people: a partition of the people's ids (every id in exactly one group; people in
/// no group are groups of one). Groups are in the order of their first member in `people`, and
/// members in the order of `people`. Objects matter twice: an object nearer than any person keeps
/// a person without a heading out of a group, and with one_focus_per_person a member that faces
/// an object better than its group's centre leaves the group. A person with a non-finite
/// position is a group of one; a non-finite yaw is an unknown heading, a non-finite velocity a
/// still person. Ids should be unique (validateScene checks scenes).
/// @throws ConfigError when params.validate() does.
std::vector<std::vector<EntityId>> detectGroups(const std::vector<PersonObservation>& people,
                                                const std::vector<Object>& objects,
                                                const InteractionParams& params = {});

/// detectGroups of observePeople(scene, params.use_headings) and the scene's objects.
std::vector<std::vector<EntityId>> detectGroups(const Scene& scene,
                                                const InteractionParams& params = {});

/// Interactions of people and objects, as SocNav1 lists them: every pair of members of each
/// group both ways ({a, b} and {b, a}, human-human), then each person's object once
/// ({human, object}). Deterministic: the same input gives the same list in the same order.
/// @throws ConfigError when params.validate() does.
std::vector<Interaction> detectInteractions(const std::vector<PersonObservation>& people,
                                            const std::vector<Object>& objects,
                                            const InteractionParams& params = {});

/// detectInteractions of observePeople(scene, params.use_headings) and the scene's objects. The
/// scene's own interactions are ignored.
std::vector<Interaction> detectInteractions(const Scene& scene,
                                            const InteractionParams& params = {});

/// Counts of undirected pairs, detected against labelled.
struct PairCounts {
  std::size_t true_positives = 0;   ///< labelled and detected
  std::size_t false_positives = 0;  ///< detected, not labelled
  std::size_t false_negatives = 0;  ///< labelled, not detected

  std::size_t labelled() const { return true_positives + false_negatives; }
  std::size_t detected() const { return true_positives + false_positives; }
  /// TP / (TP + FP); NaN when nothing was detected.
  double precision() const;
  /// TP / (TP + FN); NaN when nothing was labelled.
  double recall() const;
  /// Harmonic mean of precision and recall; NaN when either is NaN, 0 when both are 0.
  double f1() const;
  PairCounts& operator+=(const PairCounts& other);
};

/// Pair counts of one or more scenes, human-human and human-object separately.
struct InteractionScores {
  PairCounts human_human;
  PairCounts human_object;
  InteractionScores& operator+=(const InteractionScores& other);
};

/// Scores `detected` against the scene's own interactions (the labels). Both lists are read as
/// sets of undirected pairs ({a, b} and {b, a} count once); a pair is human-human when both ids
/// are humans of the scene, human-object when one is a human and the other an object, and left
/// out otherwise (unknown ids, object-object, a self link).
InteractionScores scoreInteractions(const Scene& labelled,
                                    const std::vector<Interaction>& detected);

}  // namespace sngnn2d
