// Interactions from positions: F-formations, walking groups and object uses (interactions.hpp has
// the method; docs/engine.md "Interactions from positions" the reasons and the measurements).
#include "sngnn2d/interactions.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <unordered_map>
#include <utility>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d {

void InteractionParams::validate() const {
  constexpr const char* kWhere = "InteractionParams";
  constexpr double kPi = std::numbers::pi;
  check::nonNegative(still_max_speed_mps, kWhere, "still_max_speed_mps");
  check::that(std::isfinite(max_facing_error_rad) && max_facing_error_rad > 0.0 &&
                  max_facing_error_rad < kPi,
              kWhere, "max_facing_error_rad", max_facing_error_rad, "must be in (0, pi)");
  check::positive(max_centre_distance_m, kWhere, "max_centre_distance_m");
  check::that(std::isfinite(max_radius_ratio) && max_radius_ratio >= 1.0, kWhere,
              "max_radius_ratio", max_radius_ratio, "must be finite and >= 1");
  check::nonNegative(max_centre_offset, kWhere, "max_centre_offset");
  check::nonNegative(proximity_min_distance_m, kWhere, "proximity_min_distance_m");
  check::positive(proximity_max_distance_m, kWhere, "proximity_max_distance_m");
  check::that(proximity_min_distance_m <= proximity_max_distance_m, kWhere,
              "proximity_min_distance_m", proximity_min_distance_m,
              "must be <= proximity_max_distance_m = " + check::num(proximity_max_distance_m));
  check::positive(walking_max_distance_m, kWhere, "walking_max_distance_m");
  check::nonNegative(walking_max_speed_difference_mps, kWhere, "walking_max_speed_difference_mps");
  check::positive(object_max_distance_m, kWhere, "object_max_distance_m");
  check::that(std::isfinite(object_max_facing_error_rad) && object_max_facing_error_rad > 0.0 &&
                  object_max_facing_error_rad < kPi,
              kWhere, "object_max_facing_error_rad", object_max_facing_error_rad,
              "must be in (0, pi)");
  check::positive(object_proximity_max_distance_m, kWhere, "object_proximity_max_distance_m");
}

std::vector<PersonObservation> observePeople(const Scene& scene, bool with_headings) {
  std::vector<PersonObservation> people;
  people.reserve(scene.humans.size());
  for (const Human& h : scene.humans) {
    PersonObservation p;
    p.id = h.id;
    p.x = h.x;
    p.y = h.y;
    if (with_headings) p.yaw = h.yaw;
    p.vx = h.vx;
    p.vy = h.vy;
    people.push_back(p);
  }
  return people;
}

namespace {

/// Weight of the pull of the o-space centre towards the members, against 1 for each member's
/// vote. Small, so that the votes decide the centre (a ring of three has it where their heading
/// lines cross); not zero, so that a group with one heading still has a unique centre (on that
/// heading's line, level with the members).
constexpr double kCentrePull = 0.1;
/// A member closer than this to the o-space centre stands on it [m]: no direction to face.
constexpr double kMinCentreDistance = 1e-6;

/// A person prepared for the detector.
struct Person {
  EntityId id = 0;
  Point2 p = Point2::Zero();
  std::optional<Point2> heading;  ///< unit vector; empty when unknown
  Point2 v = Point2::Zero();
  bool usable = false;  ///< finite position
  bool still = false;
};

/// The nearest entity of a still person: a still human or an object.
struct Nearest {
  enum class Kind { None, Human, Object } kind = Kind::None;
  std::size_t index = 0;  ///< into the people or the objects
  double distance = std::numeric_limits<double>::infinity();
};

class Detector {
 public:
  Detector(const std::vector<PersonObservation>& people, const std::vector<Object>& objects,
           const InteractionParams& params)
      : params_(params), objects_(objects) {
    params_.validate();
    people_.reserve(people.size());
    for (const PersonObservation& o : people) {
      Person q;
      q.id = o.id;
      q.p = Point2(o.x, o.y);
      q.usable = std::isfinite(o.x) && std::isfinite(o.y);
      if (o.yaw && std::isfinite(*o.yaw)) q.heading = Point2(std::cos(*o.yaw), std::sin(*o.yaw));
      if (std::isfinite(o.vx) && std::isfinite(o.vy)) q.v = Point2(o.vx, o.vy);
      q.still = q.usable && q.v.norm() < params_.still_max_speed_mps;
      people_.push_back(q);
    }
    for (const Object& ob : objects_) {
      object_usable_.push_back(std::isfinite(ob.x) && std::isfinite(ob.y));
    }
    computeNearest();
  }

  /// What the detector found: groups (a partition of the people, as indices in input order) and
  /// the object each person uses (-1 for none).
  struct Result {
    std::vector<std::vector<std::size_t>> groups;
    std::vector<long> object_of;
  };

  Result run() const {
    Result out;
    out.object_of.assign(people_.size(), -1);
    std::vector<ObjectUse> uses(people_.size());
    for (std::size_t k = 0; k < people_.size(); ++k) uses[k] = objectUse(k);
    std::vector<bool> grouped(people_.size(), false);
    for (const Candidate& f : formations()) {
      std::vector<std::size_t> stay;
      std::vector<std::size_t> leave;
      for (std::size_t m = 0; m < f.members.size(); ++m) {
        const std::size_t k = f.members[m];
        // One focus: a member that fits its object better than its group goes to the object.
        const bool to_object =
            params_.one_focus_per_person && uses[k].object >= 0 && uses[k].misfit < f.misfits[m];
        (to_object ? leave : stay).push_back(k);
      }
      if (!leave.empty() && !evaluate(stay)) stay.clear();  // what is left does not hold
      if (stay.size() >= 2) {
        for (std::size_t k : stay) grouped[k] = true;
        out.groups.push_back(std::move(stay));
      }
    }
    if (params_.walking_groups) {
      for (std::vector<std::size_t>& g : walkingGroups()) {
        for (std::size_t k : g) grouped[k] = true;
        out.groups.push_back(std::move(g));
      }
    }
    for (std::size_t k = 0; k < people_.size(); ++k) {
      if (!grouped[k]) out.groups.push_back({k});
      if (uses[k].object >= 0 && (!grouped[k] || !params_.one_focus_per_person)) {
        out.object_of[k] = uses[k].object;
      }
    }
    // Members in input order, groups in the order of their first member.
    for (std::vector<std::size_t>& g : out.groups) std::sort(g.begin(), g.end());
    std::sort(out.groups.begin(), out.groups.end(),
              [](const auto& a, const auto& b) { return a.front() < b.front(); });
    return out;
  }

  const Person& person(std::size_t k) const { return people_[k]; }

 private:
  Point2 objectPoint(std::size_t o) const { return Point2(objects_[o].x, objects_[o].y); }

  /// Angle between a unit vector and a non-zero vector [rad], in [0, pi].
  static double angleBetween(const Point2& unit, const Point2& to) {
    const double cosine = std::clamp(unit.dot(to) / to.norm(), -1.0, 1.0);
    return std::acos(cosine);
  }

  /// An object a person may use, and how badly it fits in [0, 1] (0: faced straight on).
  struct ObjectUse {
    long object = -1;  ///< -1: none
    double misfit = 1.0;
  };

  /// The object person k faces most directly within the limits (the nearer one on a tie); for a
  /// person without a heading, the object that is its nearest entity when it is the object's
  /// nearest still human, within object_proximity_max_distance_m (misfit 1, a position being the
  /// weakest evidence). None for a moving person.
  ObjectUse objectUse(std::size_t k) const {
    ObjectUse use;
    const Person& q = people_[k];
    if (!q.still) return use;
    if (!q.heading) {
      const Nearest& n = nearest_[k];
      if (n.kind == Nearest::Kind::Object &&
          n.distance <= params_.object_proximity_max_distance_m &&
          nearest_human_of_object_[n.index] == static_cast<long>(k)) {
        use.object = static_cast<long>(n.index);
      }
      return use;
    }
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t o = 0; o < objects_.size(); ++o) {
      if (!object_usable_[o]) continue;
      const Point2 to = objectPoint(o) - q.p;
      const double d = to.norm();
      if (d > params_.object_max_distance_m || d < kMinCentreDistance) continue;
      const double error = angleBetween(*q.heading, to);
      if (error > params_.object_max_facing_error_rad) continue;
      const double misfit = error / params_.object_max_facing_error_rad;
      if (use.object < 0 || misfit < use.misfit || (misfit == use.misfit && d < best_distance)) {
        use = ObjectUse{static_cast<long>(o), misfit};
        best_distance = d;
      }
    }
    return use;
  }

  /// Nearest entity of every still person (still humans and objects), and nearest still human
  /// of every object.
  void computeNearest() {
    nearest_.assign(people_.size(), Nearest{});
    nearest_human_of_object_.assign(objects_.size(), -1);
    std::vector<double> object_best(objects_.size(), std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < people_.size(); ++k) {
      if (!people_[k].still) continue;
      Nearest& n = nearest_[k];
      for (std::size_t j = 0; j < people_.size(); ++j) {
        if (j == k || !people_[j].still) continue;
        const double d = (people_[j].p - people_[k].p).norm();
        if (d < n.distance) n = Nearest{Nearest::Kind::Human, j, d};
      }
      for (std::size_t o = 0; o < objects_.size(); ++o) {
        if (!object_usable_[o]) continue;
        const double d = (objectPoint(o) - people_[k].p).norm();
        if (d < n.distance) n = Nearest{Nearest::Kind::Object, o, d};
        if (d < object_best[o]) {
          object_best[o] = d;
          nearest_human_of_object_[o] = static_cast<long>(k);
        }
      }
    }
  }

  /// The o-space centre of a set of people, GCFF's vote with a stride fitted to the group: each
  /// member with a heading h at p votes for p + r h, and (c, r) minimise
  ///   sum over members with a heading of |p + r h - c|^2 + kCentrePull sum over all |c - p|^2.
  /// Without a heading among the members, the centroid.
  Point2 centreOf(const std::vector<std::size_t>& members) const {
    // Normal equations in z = (c_x, c_y, r):
    //   (n_h + w n) c - r H = sum_h p + w sum p,   -H^T c + n_h r = -sum_h h^T p,
    // with H = sum of the headings; the Schur complement n_h - |H|^2 / (n_h + w n) > 0 when
    // n_h >= 1, so the system is regular.
    double n_h = 0.0;
    Point2 sum_h = Point2::Zero(), sum_hp = Point2::Zero(), sum_p = Point2::Zero();
    double sum_h_dot_p = 0.0;
    for (std::size_t k : members) {
      const Person& q = people_[k];
      sum_p += q.p;
      if (!q.heading) continue;
      n_h += 1.0;
      sum_h += *q.heading;
      sum_hp += q.p;
      sum_h_dot_p += q.heading->dot(q.p);
    }
    const double n = static_cast<double>(members.size());
    if (n_h == 0.0) return sum_p / n;
    const double a = n_h + kCentrePull * n;
    Eigen::Matrix3d m;
    m << a, 0.0, -sum_h.x(), 0.0, a, -sum_h.y(), -sum_h.x(), -sum_h.y(), n_h;
    const Eigen::Vector3d rhs(sum_hp.x() + kCentrePull * sum_p.x(),
                              sum_hp.y() + kCentrePull * sum_p.y(), -sum_h_dot_p);
    const Eigen::Vector3d z = m.ldlt().solve(rhs);
    return Point2(z.x(), z.y());
  }

  /// How badly person k fits a group centred at c of mean radius r with the given members, in
  /// [0, 1] (0 perfect), or nullopt when it does not fit at all. A person with a heading must
  /// face c; one without must have a member as its nearest entity, within the proximity band.
  std::optional<double> misfit(std::size_t k, const Point2& c, double r,
                               const std::vector<std::size_t>& members) const {
    const Person& q = people_[k];
    const Point2 to = c - q.p;
    const double rk = to.norm();
    if (rk < kMinCentreDistance || rk > params_.max_centre_distance_m) return std::nullopt;
    if (rk > r * params_.max_radius_ratio || rk * params_.max_radius_ratio < r) {
      return std::nullopt;
    }
    if (q.heading) {
      const double error = angleBetween(*q.heading, to);
      if (error > params_.max_facing_error_rad) return std::nullopt;
      return error / params_.max_facing_error_rad;
    }
    const Nearest& n = nearest_[k];
    if (n.kind != Nearest::Kind::Human) return std::nullopt;
    if (std::find(members.begin(), members.end(), n.index) == members.end()) return std::nullopt;
    if (n.distance < params_.proximity_min_distance_m ||
        n.distance > params_.proximity_max_distance_m) {
      return std::nullopt;
    }
    return 1.0;  // a position is the weakest evidence
  }

  struct Candidate {
    std::vector<std::size_t> members;  ///< sorted
    std::vector<double> misfits;       ///< of each member
    double cost = 0.0;                 ///< mean misfit
  };

  /// The group `members` forms, with its cost, or nullopt when it is not an F-formation.
  std::optional<Candidate> evaluate(const std::vector<std::size_t>& members) const {
    if (members.size() < 2) return std::nullopt;
    const Point2 c = centreOf(members);
    Point2 centroid = Point2::Zero();
    double r = 0.0;
    for (std::size_t k : members) {
      centroid += people_[k].p;
      r += (c - people_[k].p).norm();
    }
    centroid /= static_cast<double>(members.size());
    r /= static_cast<double>(members.size());
    if ((c - centroid).norm() > params_.max_centre_offset * r) return std::nullopt;
    Candidate out{members, {}, 0.0};
    for (std::size_t k : members) {
      const std::optional<double> m = misfit(k, c, r, members);
      if (!m) return std::nullopt;
      out.misfits.push_back(*m);
      out.cost += *m;
    }
    out.cost /= static_cast<double>(members.size());
    return out;
  }

  /// Whether candidate a beats candidate b: more members, then a smaller misfit.
  static bool better(const Candidate& a, const Candidate& b) {
    if (a.members.size() != b.members.size()) return a.members.size() > b.members.size();
    return a.cost < b.cost;
  }

  /// The best F-formation seeded by the pair (i, j) among the free people. The pair gives a
  /// first centre (where their heading lines meet); whoever fits it joins, the centre is refitted
  /// to the members, and so on until the members no longer change. The pair need not hold on its
  /// own: two members of a ring of three face the ring's centre, not each other's midpoint.
  std::optional<Candidate> grow(std::size_t i, std::size_t j, const std::vector<bool>& free) const {
    std::vector<std::size_t> members{std::min(i, j), std::max(i, j)};
    {
      // The seed must fit its own centre (facing it, or nearest to each other without headings).
      const Point2 c = centreOf(members);
      const double r = 0.5 * ((c - people_[i].p).norm() + (c - people_[j].p).norm());
      if (!misfit(i, c, r, members) || !misfit(j, c, r, members)) return std::nullopt;
    }
    std::optional<Candidate> best = evaluate(members);
    for (int round = 0; round < 4; ++round) {
      const Point2 c = centreOf(members);
      double r = 0.0;
      for (std::size_t k : members) r += (c - people_[k].p).norm();
      r /= static_cast<double>(members.size());
      std::vector<std::size_t> next{i, j};
      for (std::size_t k = 0; k < people_.size(); ++k) {
        if (k == i || k == j || !free[k]) continue;
        if (misfit(k, c, r, members)) next.push_back(k);
      }
      std::sort(next.begin(), next.end());
      if (next == members) break;
      members = std::move(next);
      if (const std::optional<Candidate> grown = evaluate(members)) {
        if (!best || better(*grown, *best)) best = grown;
      }
    }
    return best;
  }

  /// F-formations of still people, taken greedily: the largest candidate first, then the one with
  /// the smallest misfit; its members leave the pool and the candidates are recomputed.
  std::vector<Candidate> formations() const {
    std::vector<Candidate> out;
    std::vector<bool> free(people_.size());
    for (std::size_t k = 0; k < people_.size(); ++k) free[k] = people_[k].still;
    const double reach = 2.0 * params_.max_centre_distance_m;
    while (true) {
      std::optional<Candidate> best;
      for (std::size_t i = 0; i < people_.size(); ++i) {
        if (!free[i]) continue;
        for (std::size_t j = i + 1; j < people_.size(); ++j) {
          if (!free[j] || (people_[i].p - people_[j].p).norm() > reach) continue;
          const std::optional<Candidate> c = grow(i, j, free);
          if (!c) continue;
          if (!best || better(*c, *best)) best = c;
        }
      }
      if (!best) break;
      for (std::size_t k : best->members) free[k] = false;
      out.push_back(std::move(*best));
    }
    return out;
  }

  /// Walking groups: moving people linked when close with similar velocities, chained.
  std::vector<std::vector<std::size_t>> walkingGroups() const {
    const std::size_t n = people_.size();
    std::vector<std::size_t> root(n);
    for (std::size_t k = 0; k < n; ++k) root[k] = k;
    auto find = [&root](std::size_t k) {
      while (root[k] != k) k = root[k] = root[root[k]];
      return k;
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (!people_[i].usable || people_[i].still) continue;
      for (std::size_t j = i + 1; j < n; ++j) {
        if (!people_[j].usable || people_[j].still) continue;
        if ((people_[i].p - people_[j].p).norm() > params_.walking_max_distance_m) continue;
        if ((people_[i].v - people_[j].v).norm() > params_.walking_max_speed_difference_mps) {
          continue;
        }
        root[find(j)] = find(i);
      }
    }
    std::unordered_map<std::size_t, std::vector<std::size_t>> by_root;
    for (std::size_t k = 0; k < n; ++k) {
      if (people_[k].usable && !people_[k].still) by_root[find(k)].push_back(k);
    }
    std::vector<std::vector<std::size_t>> out;
    for (auto& [r, g] : by_root) {
      if (g.size() >= 2) out.push_back(std::move(g));
    }
    std::sort(out.begin(), out.end());  // deterministic whatever the hash order
    return out;
  }

  InteractionParams params_;
  const std::vector<Object>& objects_;
  std::vector<Person> people_;
  std::vector<bool> object_usable_;
  std::vector<Nearest> nearest_;
  std::vector<long> nearest_human_of_object_;  ///< -1 when no still human
};

}  // namespace

std::vector<std::vector<EntityId>> detectGroups(const std::vector<PersonObservation>& people,
                                                const std::vector<Object>& objects,
                                                const InteractionParams& params) {
  const Detector detector(people, objects, params);
  std::vector<std::vector<EntityId>> out;
  for (const std::vector<std::size_t>& g : detector.run().groups) {
    std::vector<EntityId> ids;
    ids.reserve(g.size());
    for (std::size_t k : g) ids.push_back(detector.person(k).id);
    out.push_back(std::move(ids));
  }
  return out;
}

std::vector<std::vector<EntityId>> detectGroups(const Scene& scene,
                                                const InteractionParams& params) {
  return detectGroups(observePeople(scene, params.use_headings), scene.objects, params);
}

std::vector<Interaction> detectInteractions(const std::vector<PersonObservation>& people,
                                            const std::vector<Object>& objects,
                                            const InteractionParams& params) {
  const Detector detector(people, objects, params);
  const Detector::Result found = detector.run();
  std::vector<Interaction> out;
  for (const std::vector<std::size_t>& g : found.groups) {
    for (std::size_t a = 0; a < g.size(); ++a) {
      for (std::size_t b = a + 1; b < g.size(); ++b) {
        const EntityId ia = detector.person(g[a]).id, ib = detector.person(g[b]).id;
        out.push_back({ia, ib});
        out.push_back({ib, ia});
      }
    }
  }
  for (std::size_t k = 0; k < found.object_of.size(); ++k) {
    if (found.object_of[k] >= 0) {
      out.push_back(
          {detector.person(k).id, objects[static_cast<std::size_t>(found.object_of[k])].id});
    }
  }
  return out;
}

std::vector<Interaction> detectInteractions(const Scene& scene, const InteractionParams& params) {
  return detectInteractions(observePeople(scene, params.use_headings), scene.objects, params);
}

// ---- Scoring --------------------------------------------------------------------------------

double PairCounts::precision() const {
  if (detected() == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(true_positives) / static_cast<double>(detected());
}

double PairCounts::recall() const {
  if (labelled() == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(true_positives) / static_cast<double>(labelled());
}

double PairCounts::f1() const {
  const double p = precision(), r = recall();
  if (std::isnan(p) || std::isnan(r)) return std::numeric_limits<double>::quiet_NaN();
  if (p + r == 0.0) return 0.0;
  return 2.0 * p * r / (p + r);
}

PairCounts& PairCounts::operator+=(const PairCounts& other) {
  true_positives += other.true_positives;
  false_positives += other.false_positives;
  false_negatives += other.false_negatives;
  return *this;
}

InteractionScores& InteractionScores::operator+=(const InteractionScores& other) {
  human_human += other.human_human;
  human_object += other.human_object;
  return *this;
}

namespace {

enum class PairKind { HumanHuman, HumanObject, Other };

using PairSet = std::set<std::pair<EntityId, EntityId>>;

/// Undirected pairs of each kind.
void collectPairs(const std::vector<Interaction>& links, const std::set<EntityId>& humans,
                  const std::set<EntityId>& objects, PairSet& human_human, PairSet& human_object) {
  for (const Interaction& link : links) {
    if (link.a == link.b) continue;
    const bool ha = humans.contains(link.a), hb = humans.contains(link.b);
    const bool oa = objects.contains(link.a), ob = objects.contains(link.b);
    const std::pair<EntityId, EntityId> key{std::min(link.a, link.b), std::max(link.a, link.b)};
    if (ha && hb) {
      human_human.insert(key);
    } else if ((ha && ob) || (oa && hb)) {
      human_object.insert(key);
    }
  }
}

PairCounts countPairs(const PairSet& labelled, const PairSet& detected) {
  PairCounts c;
  for (const auto& pair : detected) {
    if (labelled.contains(pair)) {
      ++c.true_positives;
    } else {
      ++c.false_positives;
    }
  }
  c.false_negatives = labelled.size() - c.true_positives;
  return c;
}

}  // namespace

InteractionScores scoreInteractions(const Scene& labelled,
                                    const std::vector<Interaction>& detected) {
  std::set<EntityId> humans, objects;
  for (const Human& h : labelled.humans) humans.insert(h.id);
  for (const Object& o : labelled.objects) objects.insert(o.id);
  PairSet label_hh, label_ho, found_hh, found_ho;
  collectPairs(labelled.interactions, humans, objects, label_hh, label_ho);
  collectPairs(detected, humans, objects, found_hh, found_ho);
  InteractionScores s;
  s.human_human = countPairs(label_hh, found_hh);
  s.human_object = countPairs(label_ho, found_ho);
  return s;
}

}  // namespace sngnn2d
