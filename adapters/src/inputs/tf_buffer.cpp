// TF buffer: per child frame a parent and a sorted, bounded history (dynamic) or one transform
// (static); lookups walk both frames up to their common ancestor (inputs/tf_buffer.hpp).
#include "sngnn2d/adapters/inputs/tf_buffer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <sstream>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::adapters {

namespace {

constexpr std::string_view kLookup = "TfBuffer::lookup";
constexpr std::string_view kInsert = "TfBuffer::insert";
constexpr TfTimeNs kNsPerS = 1'000'000'000LL;
// tf2's QUATERNION_NORMALIZATION_TOLERANCE: |x^2 + y^2 + z^2 + w^2 - 1| must stay below it.
constexpr double kQuaternionTolerance = 1e-2;
// Stamps a builtin_interfaces/Time can hold (int32 seconds): |stamp| < 2^31 s. Keeping stamps in
// this range keeps every difference of two stamps within int64.
constexpr TfTimeNs kMaxAbsStampNs = (TfTimeNs{1} << 31) * kNsPerS;
// How many known frames an "unknown frame" message lists before "...".
constexpr std::size_t kFramesListed = 20;

/// "12.500000000" (seconds with every nanosecond), "-0.000000001".
std::string seconds(TfTimeNs ns) {
  const bool negative = ns < 0;
  // |INT64_MIN| does not fit: go through unsigned.
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(ns + 1)) + 1U : static_cast<std::uint64_t>(ns);
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(magnitude / kNsPerS),
                static_cast<unsigned long long>(magnitude % kNsPerS));
  return buffer.data();
}

/// b - a as seconds() prints it, exact; in double when the difference does not fit int64.
std::string gap(TfTimeNs a, TfTimeNs b) {
  TfTimeNs d = 0;
  if (__builtin_sub_overflow(b, a, &d)) {
    return check::num((static_cast<double>(b) - static_cast<double>(a)) / 1e9);
  }
  return seconds(d);
}

std::string quoted(std::string_view s) {
  std::string out("'");
  out += s;
  out += '\'';
  return out;
}

/// Empty or leading '/': the error message, else nullopt (tf2's validateFrameId).
std::optional<std::string> invalidFrameId(std::string_view id, std::string_view argument) {
  if (id.empty()) return std::string(kLookup) + ": " + std::string(argument) + " is empty";
  if (id.front() == '/') {
    return std::string(kLookup) + ": " + std::string(argument) + " " + quoted(id) +
           " starts with '/'; tf2 frame ids never do (use " + quoted(id.substr(1)) + ")";
  }
  return std::nullopt;
}

/// Strips one leading '/', as tf2's stripSlash.
std::string_view stripSlash(std::string_view id) {
  return (!id.empty() && id.front() == '/') ? id.substr(1) : id;
}

TfLookupResult failure(TfErrorKind kind, std::string message, double extrapolation_s = 0.0) {
  TfLookupResult r;
  r.error_kind = kind;
  r.error = std::move(message);
  r.extrapolation_s = extrapolation_s;
  return r;
}

/// b - a [s]; in double, so that any two int64 stamps give a finite, non-wrapping answer.
double durationSeconds(TfTimeNs a, TfTimeNs b) {
  return (static_cast<double>(b) - static_cast<double>(a)) / static_cast<double>(kNsPerS);
}

}  // namespace

TfTimeNs tfTimeFromSeconds(double s) {
  check::that(std::isfinite(s) && std::abs(s) < 9.2e9, "tfTimeFromSeconds", "seconds", s,
              "must be finite and within +-9.2e9 s");
  return static_cast<TfTimeNs>(std::llround(s * 1e9));
}

std::string_view toString(TfErrorKind kind) {
  switch (kind) {
    case TfErrorKind::InvalidFrameId:
      return "invalid frame id";
    case TfErrorKind::UnknownFrame:
      return "unknown frame";
    case TfErrorKind::NotConnected:
      return "frames not connected";
    case TfErrorKind::ExtrapolationPast:
      return "extrapolation into the past";
    case TfErrorKind::ExtrapolationFuture:
      return "extrapolation into the future";
    case TfErrorKind::Loop:
      return "loop in the TF tree";
  }
  return "unknown error";
}

void TfBufferOptions::validate() const {
  constexpr std::string_view where = "TfBufferOptions::validate";
  check::that(std::isfinite(history_s) && history_s > 0.0 && history_s <= 3600.0, where,
              "history_s", history_s, "must be finite and in (0, 3600]");
  check::that(max_samples_per_edge >= 2 && max_samples_per_edge <= 1'000'000, where,
              "max_samples_per_edge", static_cast<double>(max_samples_per_edge),
              "must be in [2, 1000000]");
  check::that(max_frames >= 1 && max_frames <= 100'000, where, "max_frames",
              static_cast<double>(max_frames), "must be in [1, 100000]");
}

TfBuffer::TfBuffer(const TfBufferOptions& options) : options_(options) {
  options_.validate();
  history_ns_ = static_cast<TfTimeNs>(std::llround(options_.history_s * 1e9));
}

TfInsertReport TfBuffer::insert(std::span<const TransformStamped> transforms, bool is_static) {
  TfInsertReport report;
  auto problem = [&](const std::string& message) {
    if (report.first_problem.empty()) report.first_problem = std::string(kInsert) + ": " + message;
  };
  const std::unique_lock lock(mutex_);
  for (const TransformStamped& t : transforms) {
    const std::string_view child = stripSlash(t.child_frame);
    const std::string_view parent = stripSlash(t.parent_frame);
    const std::string edge_name = quoted(parent) + " -> " + quoted(child);
    if (child.empty() || parent.empty()) {
      ++report.rejected_invalid;
      problem("transform " + edge_name +
              " ignored: " + (child.empty() ? "child_frame_id" : "header.frame_id") + " is empty");
      continue;
    }
    if (child == parent) {
      ++report.rejected_invalid;
      problem("transform " + edge_name + " ignored: parent and child are the same frame");
      continue;
    }
    const Eigen::Vector4d q = t.rotation.coeffs();
    if (!t.translation.allFinite() || !q.allFinite()) {
      ++report.rejected_invalid;
      problem("transform " + edge_name + " ignored: a non-finite translation or rotation");
      continue;
    }
    if (std::abs(q.squaredNorm() - 1.0) >= kQuaternionTolerance) {
      ++report.rejected_invalid;
      problem("transform " + edge_name + " ignored: quaternion norm " + check::num(q.norm()) +
              " is not 1 (tf2 refuses it too)");
      continue;
    }
    if (t.stamp_ns < -kMaxAbsStampNs || t.stamp_ns >= kMaxAbsStampNs) {
      ++report.rejected_invalid;
      problem("transform " + edge_name + " ignored: stamp " + seconds(t.stamp_ns) +
              " s is beyond builtin_interfaces/Time (int32 seconds)");
      continue;
    }
    if (child.size() != t.child_frame.size() || parent.size() != t.parent_frame.size()) {
      ++report.stripped_slash;
      problem("frame ids of " + quoted(t.parent_frame) + " -> " + quoted(t.child_frame) +
              " start with '/': stored as " + edge_name + " (as tf2 does)");
    }
    Sample sample{t.stamp_ns, t.translation, t.rotation.normalized()};

    auto it = edges_.find(child);
    if (it == edges_.end()) {
      if (edges_.size() >= options_.max_frames) {
        ++report.rejected_frame_limit;
        problem("transform " + edge_name + " ignored: already " + std::to_string(edges_.size()) +
                " child frames (max_frames)");
        continue;
      }
      it = edges_.emplace(std::string(child), Edge{}).first;
      it->second.parent = std::string(parent);
      ++parent_refs_[it->second.parent];
    }
    Edge& edge = it->second;
    const bool restart =
        edge.parent != parent || edge.is_static != is_static || is_static || edge.samples.empty();
    if (restart) {
      if (edge.parent != parent) {
        auto ref = parent_refs_.find(edge.parent);
        if (ref != parent_refs_.end() && --ref->second == 0) parent_refs_.erase(ref);
        edge.parent = std::string(parent);
        ++parent_refs_[edge.parent];
      }
      edge.is_static = is_static;
      edge.samples.clear();
      edge.samples.push_back(sample);
      ++report.stored;
      continue;
    }
    std::deque<Sample>& s = edge.samples;
    const TfTimeNs newest = s.back().stamp_ns;
    if (sample.stamp_ns < newest && newest - sample.stamp_ns > history_ns_) {
      ++report.rejected_old;
      problem("transform " + edge_name + " at " + seconds(sample.stamp_ns) +
              " s ignored: " + seconds(newest - sample.stamp_ns) + " s older than the newest (" +
              seconds(newest) + " s), beyond the " + check::num(options_.history_s) + " s history");
      continue;
    }
    const auto pos =
        std::lower_bound(s.begin(), s.end(), sample.stamp_ns,
                         [](const Sample& a, TfTimeNs stamp) { return a.stamp_ns < stamp; });
    if (pos != s.end() && pos->stamp_ns == sample.stamp_ns) {
      ++report.rejected_repeated;
      problem("transform " + edge_name + " at " + seconds(sample.stamp_ns) +
              " s ignored: a sample with that stamp is already held");
      continue;
    }
    s.insert(pos, sample);
    ++report.stored;
    const TfTimeNs latest = s.back().stamp_ns;
    while (latest - s.front().stamp_ns > history_ns_) s.pop_front();
    while (s.size() > options_.max_samples_per_edge) s.pop_front();
  }
  return report;
}

bool TfBuffer::knownLocked(std::string_view frame) const {
  return edges_.find(frame) != edges_.end() || parent_refs_.find(frame) != parent_refs_.end();
}

TfLookupResult TfBuffer::tryLookup(std::string_view target_frame, std::string_view source_frame,
                                   TfTimeNs time_ns) const {
  if (auto e = invalidFrameId(target_frame, "target_frame")) {
    return failure(TfErrorKind::InvalidFrameId, std::move(*e));
  }
  if (auto e = invalidFrameId(source_frame, "source_frame")) {
    return failure(TfErrorKind::InvalidFrameId, std::move(*e));
  }
  const std::string what =
      "looking up target " + quoted(target_frame) + " from source " + quoted(source_frame) +
      " at " +
      (time_ns == kLatestTime ? std::string("the latest common time") : seconds(time_ns) + " s");

  const std::shared_lock lock(mutex_);
  TfLookupResult result;
  result.stamp_ns = time_ns;
  if (target_frame == source_frame) {
    // The identity, even for a frame nobody published (tf2: "Identity case does not need to be
    // validated"): people given in base_link work on a robot without TF. At time 0 tf2 stamps
    // it with the newest sample of the frame's own edge to its parent (0 for a static edge, a
    // root or an unknown frame); so do we.
    if (time_ns == kLatestTime) {
      const auto it = edges_.find(source_frame);
      if (it != edges_.end() && !it->second.is_static) {
        result.stamp_ns = it->second.samples.back().stamp_ns;
      }
    }
    return result;
  }
  for (const auto& [frame, argument] :
       {std::pair{target_frame, "target_frame"}, std::pair{source_frame, "source_frame"}}) {
    if (knownLocked(frame)) continue;
    std::string known;
    std::size_t listed = 0;
    for (const std::string& f : framesLocked()) {
      if (listed == kFramesListed) {
        known += ", ...";
        break;
      }
      known += (listed++ == 0 ? "" : ", ") + f;
    }
    return failure(TfErrorKind::UnknownFrame,
                   std::string(kLookup) + ": unknown frame " + quoted(frame) + " (" + argument +
                       "), " + what + "; known frames: " + (known.empty() ? "none" : known));
  }

  // Each chain: the frame, its parent, ..., its root. A tree of E edges has paths of at most E
  // edges, so a longer walk is a loop: the walk is bounded, whatever the publishers sent.
  struct Chain {
    std::vector<std::string_view> frames;
    std::vector<const Edge*> edges;  // edges[k]: frames[k] -> its parent frames[k + 1]
  };
  auto walk = [this](std::string_view start, Chain& chain) -> std::optional<std::string> {
    std::string_view f = start;
    for (;;) {
      chain.frames.push_back(f);
      const auto it = edges_.find(f);
      if (it == edges_.end()) return std::nullopt;
      if (chain.edges.size() > edges_.size()) {
        // Name the cycle: from the first repeated frame to its next occurrence.
        std::string cycle;
        for (std::size_t a = 0; a < chain.frames.size() && cycle.empty(); ++a) {
          for (std::size_t b = a + 1; b < chain.frames.size(); ++b) {
            if (chain.frames[a] != chain.frames[b]) continue;
            for (std::size_t k = b + 1; k-- > a;) {
              cycle += std::string(chain.frames[k]) + (k == a ? "" : " -> ");
            }
            break;
          }
        }
        return "the TF tree contains a loop (parent -> child): " + cycle;
      }
      chain.edges.push_back(&it->second);
      f = it->second.parent;
    }
  };
  Chain source;
  Chain target;
  for (auto [start, chain] : {std::pair{source_frame, &source}, std::pair{target_frame, &target}}) {
    if (auto loop = walk(start, *chain)) {
      return failure(TfErrorKind::Loop, std::string(kLookup) + ": " + *loop + ", " + what);
    }
  }
  // Common ancestor: the first frame of the target's chain that is on the source's chain.
  std::size_t s_up = 0;  // edges from the source to the ancestor
  std::size_t t_up = 0;  // edges from the target to the ancestor
  bool connected = false;
  for (t_up = 0; t_up < target.frames.size() && !connected; ++t_up) {
    for (s_up = 0; s_up < source.frames.size(); ++s_up) {
      if (source.frames[s_up] == target.frames[t_up]) {
        connected = true;
        break;
      }
    }
  }
  if (!connected) {
    return failure(TfErrorKind::NotConnected,
                   std::string(kLookup) + ": " + quoted(target_frame) + " and " +
                       quoted(source_frame) + " are not connected: " + quoted(target_frame) +
                       " is in the tree rooted at " + quoted(target.frames.back()) + ", " +
                       quoted(source_frame) + " in the tree rooted at " +
                       quoted(source.frames.back()) + "; " + what);
  }
  --t_up;  // the loop incremented once more after the match

  // The latest common time: the newest stamp every dynamic edge on the path has.
  TfTimeNs time = time_ns;
  if (time_ns == kLatestTime) {
    std::optional<TfTimeNs> common;
    auto consider = [&common](const Edge* e) {
      if (!e->is_static) {
        common =
            common ? std::min(*common, e->samples.back().stamp_ns) : e->samples.back().stamp_ns;
      }
    };
    for (std::size_t k = 0; k < s_up; ++k) consider(source.edges[k]);
    for (std::size_t k = 0; k < t_up; ++k) consider(target.edges[k]);
    time = common.value_or(kLatestTime);
  }

  // T_parent_child of one edge at `time`, or the extrapolation error.
  auto edgeAt = [&](const Edge& e, std::string_view child,
                    Eigen::Isometry3d& out) -> std::optional<TfLookupResult> {
    const std::deque<Sample>& s = e.samples;
    if (e.is_static) {
      out = makeIsometry(s.front().translation, s.front().rotation);
      return std::nullopt;
    }
    const std::string edge = quoted(e.parent) + " -> " + quoted(child);
    const std::string at = time_ns == kLatestTime ? " (the latest common time)" : "";
    if (time < s.front().stamp_ns) {
      const double by = durationSeconds(time, s.front().stamp_ns);
      return failure(TfErrorKind::ExtrapolationPast,
                     std::string(kLookup) + ": extrapolation into the past by " +
                         gap(time, s.front().stamp_ns) + " s: time " + seconds(time) + " s" + at +
                         " is before the oldest transform " + edge + " held (" +
                         seconds(s.front().stamp_ns) + " s; " + std::to_string(s.size()) +
                         " samples, history " + check::num(options_.history_s) + " s), " + what,
                     by);
    }
    if (time > s.back().stamp_ns) {
      const double by = durationSeconds(s.back().stamp_ns, time);
      return failure(TfErrorKind::ExtrapolationFuture,
                     std::string(kLookup) + ": extrapolation into the future by " +
                         gap(s.back().stamp_ns, time) + " s: time " + seconds(time) + " s" + at +
                         " is after the latest transform " + edge + " (" +
                         seconds(s.back().stamp_ns) + " s), " + what,
                     by);
    }
    const auto hi = std::lower_bound(s.begin(), s.end(), time,
                                     [](const Sample& a, TfTimeNs t) { return a.stamp_ns < t; });
    if (hi->stamp_ns == time) {
      out = makeIsometry(hi->translation, hi->rotation);
      return std::nullopt;
    }
    const Sample& b = *hi;
    const Sample& a = *(hi - 1);
    const double r =
        static_cast<double>(time - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
    out = makeIsometry((1.0 - r) * a.translation + r * b.translation,
                       a.rotation.slerp(r, b.rotation));
    return std::nullopt;
  };

  // T_ancestor_source = T_(a, f_{n-1}) * ... * T_(f_1, source): edges[k] is T_(f_{k+1}, f_k),
  // multiplied ancestor side first. Likewise for the target.
  Eigen::Isometry3d ancestor_source = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d ancestor_target = Eigen::Isometry3d::Identity();
  for (auto [chain, up, accumulated] :
       {std::tuple{&source, s_up, &ancestor_source}, std::tuple{&target, t_up, &ancestor_target}}) {
    for (std::size_t k = up; k-- > 0;) {
      Eigen::Isometry3d parent_child;
      if (auto error = edgeAt(*chain->edges[k], chain->frames[k], parent_child)) return *error;
      *accumulated = *accumulated * parent_child;
    }
  }
  result.transform = ancestor_target.inverse(Eigen::Isometry) * ancestor_source;
  result.stamp_ns = time;
  return result;
}

Eigen::Isometry3d TfBuffer::lookup(std::string_view target_frame, std::string_view source_frame,
                                   TfTimeNs time_ns) const {
  TfLookupResult r = tryLookup(target_frame, source_frame, time_ns);
  if (!r.ok()) throw TfLookupError(*r.error_kind, r.error, r.extrapolation_s);
  return r.transform;
}

bool TfBuffer::hasFrame(std::string_view frame) const {
  const std::shared_lock lock(mutex_);
  return knownLocked(frame);
}

std::vector<std::string> TfBuffer::frames() const {
  const std::shared_lock lock(mutex_);
  return framesLocked();
}

std::vector<std::string> TfBuffer::framesLocked() const {
  std::vector<std::string> all;
  for (const auto& [child, edge] : edges_) all.push_back(child);
  for (const auto& [parent, refs] : parent_refs_) all.push_back(parent);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

std::size_t TfBuffer::frameCount() const {
  const std::shared_lock lock(mutex_);
  return edges_.size();
}

std::size_t TfBuffer::sampleCount() const {
  const std::shared_lock lock(mutex_);
  std::size_t n = 0;
  for (const auto& [child, edge] : edges_) n += edge.samples.size();
  return n;
}

std::string TfBuffer::describe() const {
  const std::shared_lock lock(mutex_);
  std::ostringstream out;
  for (const auto& [child, edge] : edges_) {
    out << child << " <- " << edge.parent;
    if (edge.is_static) {
      out << " (static)\n";
    } else {
      out << " (dynamic, " << edge.samples.size() << " samples, "
          << seconds(edge.samples.front().stamp_ns) << " .. "
          << seconds(edge.samples.back().stamp_ns) << " s)\n";
    }
  }
  return out.str();
}

void TfBuffer::clear() {
  const std::unique_lock lock(mutex_);
  edges_.clear();
  parent_refs_.clear();
}

Pose2D planarPose(const Eigen::Isometry3d& transform) {
  const Eigen::Matrix3d r = transform.rotation();
  return {transform.translation().x(), transform.translation().y(), std::atan2(r(1, 0), r(0, 0))};
}

Eigen::Isometry3d makeIsometry(const Eigen::Vector3d& translation,
                               const Eigen::Quaterniond& rotation) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation.normalized().toRotationMatrix();
  t.translation() = translation;
  return t;
}

}  // namespace sngnn2d::adapters
