// A TF buffer without ROS: the transforms a ROS 2 robot publishes on /tf and /tf_static, and
// lookups between any two connected frames at a given time (docs/adapters.md, "Inputs from a ROS 2
// robot"). The semantics follow tf2's BufferCore:
//
//   lookup(target, source, t) = T_target_source at time t: p_target = T * p_source
//
// The path is source -> ... -> common ancestor <- ... <- target; each edge is one parent -> child
// transform (REP 105: map -> odom -> base_link). Dynamic edges are interpolated at t (linear for
// the translation, slerp for the rotation) when t lies within the edge's history, an exact stamp
// included; static edges hold at every time. t = kLatestTime (0) asks for the latest common time:
// the newest time at which every dynamic edge on the path has data, i.e. the minimum over those
// edges of their newest stamp (0 when the path has no dynamic edge), as tf2 does.
//
//   sngnn2d::adapters::TfBuffer tf;                                  // 10 s history
//   tf.insert(transforms_of_one_tf_message, /*is_static=*/false);     // from a listener thread
//   auto r = tf.tryLookup("base_link", "map", people_stamp_ns);       // from the assembly thread
//   if (r.ok()) { Eigen::Vector3d p_base = r.transform * p_map; }
//   else        { /* count r.error_kind, log r.error, drop this input for this cycle */ }
//
// Thread safety: every member function is internally locked (a shared mutex: lookups run
// concurrently, inserts exclude them), so listener threads may insert while another thread looks
// up. Frame ids follow tf2: never empty, never with a leading '/'. Inserted ids with a leading '/'
// are stored without it (tf2's setTransform strips it too; the report counts them), lookups with
// one are refused with a clear message (as tf2's lookupTransform refuses them).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <shared_mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::adapters {

/// A time stamp [ns], as builtin_interfaces/Time holds it (sec * 1e9 + nanosec).
using TfTimeNs = std::int64_t;

/// Asks lookup for the latest common time of the path (tf2's ros::Time(0) / TimePointZero).
inline constexpr TfTimeNs kLatestTime = 0;

/// builtin_interfaces/Time {sec, nanosec} as nanoseconds.
constexpr TfTimeNs tfTime(std::int32_t sec, std::uint32_t nanosec) {
  return static_cast<TfTimeNs>(sec) * 1'000'000'000LL + static_cast<TfTimeNs>(nanosec);
}

/// Seconds as nanoseconds, rounded to the nearest nanosecond (tests, configuration).
TfTimeNs tfTimeFromSeconds(double seconds);

/// One geometry_msgs/TransformStamped without ROS: the pose of `child_frame` in `parent_frame`
/// (p_parent = translation + rotation * p_child).
struct TransformStamped {
  std::string parent_frame;  ///< header.frame_id
  std::string child_frame;   ///< child_frame_id
  /// header.stamp [ns]; within builtin_interfaces/Time (|stamp| < 2^31 s). Static transforms hold
  /// at every time, whatever their stamp.
  TfTimeNs stamp_ns = 0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         ///< [m]
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< unit (normalised on insert)
};

/// Bounds of a TfBuffer. Validate with validate() (the constructor does).
struct TfBufferOptions {
  /// History kept per dynamic edge [s]: samples older than the edge's newest minus this are
  /// dropped (tf2's cache_time, default 10 s). Finite, in (0, 3600].
  double history_s = 10.0;
  /// Most samples kept per dynamic edge: a flood (or a very fast publisher) cannot grow memory;
  /// the oldest go first, so the history is then shorter than history_s. 2 .. 1'000'000.
  /// 2000 is 10 s at 200 Hz (about 64 bytes a sample: at most 128 kB an edge).
  std::size_t max_samples_per_edge = 2000;
  /// Most child frames (dynamic and static) held; transforms of further new child frames are
  /// refused and counted. 1 .. 100'000.
  std::size_t max_frames = 512;

  /// @throws ConfigError naming the field and the value, e.g.
  ///         "TfBufferOptions::validate: history_s = 0 must be finite and in (0, 3600]".
  void validate() const;
};

/// What an insert did with each transform.
struct TfInsertReport {
  std::size_t stored = 0;          ///< held now (static ones replace their child frame)
  std::size_t stripped_slash = 0;  ///< ids stored without their leading '/' (tf2 does too)
  /// empty id, parent == child, non-finite, quaternion norm^2 off 1 by 0.01 or more (tf2's
  /// tolerance), stamp beyond builtin_interfaces/Time
  std::size_t rejected_invalid = 0;
  std::size_t rejected_old = 0;          ///< older than the edge's newest minus history_s
  std::size_t rejected_repeated = 0;     ///< the edge already holds a sample at that stamp
  std::size_t rejected_frame_limit = 0;  ///< a new child frame beyond max_frames
  /// Message of the first rejection or strip (empty when none): one log line for the caller.
  std::string first_problem;

  std::size_t rejected() const {
    return rejected_invalid + rejected_old + rejected_repeated + rejected_frame_limit;
  }
};

/// Why a lookup failed.
enum class TfErrorKind : std::uint8_t {
  InvalidFrameId,       ///< empty, or starts with '/'
  UnknownFrame,         ///< the buffer has never heard of the frame (neither child nor parent)
  NotConnected,         ///< both frames exist, in different trees
  ExtrapolationPast,    ///< the time is older than a dynamic edge's oldest sample
  ExtrapolationFuture,  ///< the time is newer than a dynamic edge's newest sample
  Loop,                 ///< the parent links form a cycle (a broken publisher)
};

/// Name of an error kind ("unknown frame", "extrapolation into the future", ...).
std::string_view toString(TfErrorKind kind);

/// Outcome of tryLookup: the transform, or why there is none.
struct TfLookupResult {
  /// T_target_source (p_target = transform * p_source); identity when !ok().
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  /// The time the transform is for [ns]: the requested one, or the latest common time when
  /// kLatestTime was asked (0 when every edge on the path is static).
  TfTimeNs stamp_ns = 0;
  std::optional<TfErrorKind> error_kind;  ///< empty on success
  /// On failure: a message naming the function, both frames, the times and the edge at fault.
  std::string error;
  /// For the extrapolation errors: how far the time lies beyond the edge's history [s] (> 0).
  double extrapolation_s = 0.0;

  bool ok() const { return !error_kind.has_value(); }
};

/// Thrown by TfBuffer::lookup: the message of TfLookupResult::error and its kind.
class TfLookupError : public std::runtime_error {
 public:
  TfLookupError(TfErrorKind kind, const std::string& message, double extrapolation_s)
      : std::runtime_error(message), kind_(kind), extrapolation_s_(extrapolation_s) {}
  TfErrorKind kind() const { return kind_; }
  double extrapolationSeconds() const { return extrapolation_s_; }

 private:
  TfErrorKind kind_;
  double extrapolation_s_;
};

/// Dynamic and static transforms, and lookups between frames. Internally locked (see the top).
class TfBuffer {
 public:
  /// @throws ConfigError when the options are invalid (TfBufferOptions::validate).
  explicit TfBuffer(const TfBufferOptions& options = {});

  TfBuffer(const TfBuffer&) = delete;
  TfBuffer& operator=(const TfBuffer&) = delete;

  /// Stores the transforms of one tf2_msgs/TFMessage.
  /// Dynamic (`is_static` false, /tf): each sample joins its child frame's history, kept sorted
  /// by stamp (late samples are inserted in place); samples older than the edge's newest minus
  /// history_s, and a second sample at a stamp already held, are refused (tf2's TF_OLD_DATA and
  /// TF_REPEATED_DATA); the history is then pruned by age and by max_samples_per_edge.
  /// Static (`is_static` true, /tf_static): each transform replaces whatever its child frame
  /// held and holds at every time. A /tf_static publisher sends one sample with all its
  /// transforms, several publishers one sample each: inserting each sample merges them by
  /// child_frame_id, nothing else is forgotten.
  /// A child frame whose parent changes, or which switches between static and dynamic, starts
  /// afresh with the new transform (its old history is dropped).
  /// Never throws on bad transforms (they are counted in the report); only std::bad_alloc.
  TfInsertReport insert(std::span<const TransformStamped> transforms, bool is_static);
  TfInsertReport insert(const TransformStamped& transform, bool is_static) {
    return insert(std::span<const TransformStamped>(&transform, 1), is_static);
  }

  /// T_target_source at `time_ns` (kLatestTime: the latest common time; see the top).
  /// Never throws (except std::bad_alloc): failures are in the result.
  TfLookupResult tryLookup(std::string_view target_frame, std::string_view source_frame,
                           TfTimeNs time_ns) const;

  /// As tryLookup, for setup code and tests.
  /// @throws TfLookupError with the result's message and kind.
  Eigen::Isometry3d lookup(std::string_view target_frame, std::string_view source_frame,
                           TfTimeNs time_ns) const;

  /// Whether the frame is known (as a child or as a parent).
  bool hasFrame(std::string_view frame) const;
  /// Every known frame, sorted.
  std::vector<std::string> frames() const;
  /// Child frames held and samples held over all edges (memory accounting, Status).
  std::size_t frameCount() const;
  std::size_t sampleCount() const;
  /// One line per child frame: "child <- parent (static)" or
  /// "child <- parent (dynamic, N samples, first .. last s)", sorted; for logs.
  std::string describe() const;
  /// Forgets everything (for example when time jumps back: a bag restarts, a simulator resets).
  void clear();

  const TfBufferOptions& options() const { return options_; }

 private:
  struct Sample {
    TfTimeNs stamp_ns = 0;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  };
  struct Edge {
    std::string parent;
    bool is_static = false;
    std::deque<Sample> samples;  ///< sorted by stamp; static: exactly one
  };

  bool knownLocked(std::string_view frame) const;
  std::vector<std::string> framesLocked() const;

  TfBufferOptions options_;
  TfTimeNs history_ns_ = 0;
  mutable std::shared_mutex mutex_;
  std::map<std::string, Edge, std::less<>> edges_;               ///< by child frame
  std::map<std::string, std::size_t, std::less<>> parent_refs_;  ///< children naming each parent
};

/// The planar part of a 3D transform: its translation's x, y and the yaw of its x axis
/// (atan2(R(1, 0), R(0, 0))), e.g. the robot's pose in the map from lookup("map", "base_link", t).
Pose2D planarPose(const Eigen::Isometry3d& transform);

/// A 3D transform from a translation and a rotation (normalised).
Eigen::Isometry3d makeIsometry(const Eigen::Vector3d& translation,
                               const Eigen::Quaterniond& rotation);

}  // namespace sngnn2d::adapters
