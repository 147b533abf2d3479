// Scenes of the soak test: valid ones drawn from a SocNav1 JSON-lines file with a little jitter,
// and invalid ones of several kinds, each of which the node must reject (component/src/
// messages.cpp for what cannot be converted, engine/include/sngnn2d/validate.hpp for the rest).
#pragma once

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::soak {

namespace comp = sngnn2d::component;

/// The kinds of invalid scene the soak mixes in, each rejected for a different reason.
enum class InvalidKind {
  NanCoordinate,       ///< a human at x = NaN (sceneFromMsg: humans[i].x is not finite)
  TooManyHumans,       ///< max_humans + 1 humans (validateScene)
  UnknownInteraction,  ///< an interaction naming an id no entity has (validateScene)
  TwoPointRoom,        ///< a room polygon of 2 points (validateScene)
  EmptyRobotId,        ///< robot_id "" (the node's onScene)
  ZeroQuaternion,      ///< robot_pose.orientation all zero: not a unit quaternion
  AbsurdSpeed,         ///< a human at 50 m/s, above max_speed_mps (validateScene)
  FarCoordinate,       ///< an object 1 km away, beyond max_abs_coordinate_m (validateScene)
};

inline constexpr InvalidKind kInvalidKinds[] = {
    InvalidKind::NanCoordinate, InvalidKind::TooManyHumans, InvalidKind::UnknownInteraction,
    InvalidKind::TwoPointRoom,  InvalidKind::EmptyRobotId,  InvalidKind::ZeroQuaternion,
    InvalidKind::AbsurdSpeed,   InvalidKind::FarCoordinate,
};
inline constexpr std::size_t kInvalidKindCount = std::size(kInvalidKinds);

inline const char* toString(InvalidKind k) {
  switch (k) {
    case InvalidKind::NanCoordinate:
      return "nan_coordinate";
    case InvalidKind::TooManyHumans:
      return "too_many_humans";
    case InvalidKind::UnknownInteraction:
      return "unknown_interaction";
    case InvalidKind::TwoPointRoom:
      return "two_point_room";
    case InvalidKind::EmptyRobotId:
      return "empty_robot_id";
    case InvalidKind::ZeroQuaternion:
      return "zero_quaternion";
    case InvalidKind::AbsurdSpeed:
      return "absurd_speed";
    case InvalidKind::FarCoordinate:
      return "far_coordinate";
  }
  return "?";
}

/// An id no scene of the soak uses (demo scenes use small ids).
inline constexpr std::int32_t kSpareId = 100000;

inline comp::msg::Human_ humanAt(std::int32_t id, double x, double y) {
  comp::msg::Human_ h;
  h.id(id);
  h.x(x);
  h.y(y);
  return h;
}

/// Spoils a valid scene message so that the node must reject it as `kind`.
/// @param limits the node's limits (TooManyHumans sends one more than limits.max_humans).
inline void spoil(comp::msg::KeyedScene_& m, InvalidKind kind, const SceneLimits& limits) {
  switch (kind) {
    case InvalidKind::NanCoordinate:
      m.humans().push_back(humanAt(kSpareId, std::numeric_limits<double>::quiet_NaN(), 0.0));
      break;
    case InvalidKind::TooManyHumans: {
      m.interactions().clear();
      m.humans().clear();
      for (std::size_t i = 0; i <= limits.max_humans; ++i) {
        m.humans().push_back(humanAt(kSpareId + static_cast<std::int32_t>(i),
                                     -3.0 + 0.09 * static_cast<double>(i % 64), 0.5));
      }
      break;
    }
    case InvalidKind::UnknownInteraction: {
      m.humans().push_back(humanAt(kSpareId, 1.0, 1.0));
      comp::msg::Interaction_ i;
      i.a(kSpareId);
      i.b(kSpareId + 1);  // nobody
      m.interactions().push_back(i);
      break;
    }
    case InvalidKind::TwoPointRoom: {
      std::vector<geometry_msgs::msg::dds_::Point32_> points(2);
      points[0].x(-3.0f);
      points[1].x(3.0f);
      m.walls().points(points);
      break;
    }
    case InvalidKind::EmptyRobotId:
      m.robot_id("");
      break;
    case InvalidKind::ZeroQuaternion:
      m.robot_pose().orientation().w(0.0);
      break;
    case InvalidKind::AbsurdSpeed: {
      auto h = humanAt(kSpareId, 1.0, -1.0);
      h.vx(50.0);
      m.humans().push_back(h);
      break;
    }
    case InvalidKind::FarCoordinate: {
      comp::msg::Object_ o;
      o.id(kSpareId);
      o.x(1000.0);
      m.objects().push_back(o);
      break;
    }
  }
}

/// Moves every human and object of a robot-frame scene by up to `amount` metres (uniform), so
/// that consecutive scenes differ; stays well inside every limit.
inline void jitter(comp::msg::KeyedScene_& m, std::mt19937_64& rng, double amount = 0.05) {
  std::uniform_real_distribution<double> d(-amount, amount);
  for (auto& h : m.humans()) {
    h.x(h.x() + d(rng));
    h.y(h.y() + d(rng));
  }
  for (auto& o : m.objects()) {
    o.x(o.x() + d(rng));
    o.y(o.y() + d(rng));
  }
}

}  // namespace sngnn2d::soak
