// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The local path P(s) in pose space ([x, y, z, roll, pitch, yaw], see stewart/types.hpp) with its first
// and second derivatives with respect to the path parameter s. One fixed-size value type for every kind
// of path the planner follows, so that paths are built and swapped on the RT thread without allocating:
//   hold    : a single pose, s in [0, 0];
//   line    : straight pose-space segment from p0 to p1, s in [0, 1] (moves from rest);
//   hermite : cubic Hermite curve p0 -> p1 with end tangents m0, m1, s in [0, 1] (retargeting while
//             moving: it starts at the current pose with the current pose velocity direction);
//   quintic : quintic Hermite curve p0 -> p1 with end tangents m0, m1 and end second derivatives c0, c1,
//             s in [0, 1] (a jerk-limited retarget: it also matches the current pose acceleration);
//   stream  : uniform cubic B-spline through streamed samples (C2), control points in a ring buffer;
//             s counts control points and the path is known only up to s_end() (the last segment whose
//             four control points have arrived).
// Every member is noexcept and allocation-free (RT-safe).

#include <array>
#include <cstddef>
#include <cstdint>

#include "stewart/types.hpp"

namespace stewart::planner {

/// P(s), P'(s), P''(s).
struct PathPoint {
  Pose pose = Pose::Zero();
  Vec6 d1 = Vec6::Zero();  ///< dP/ds
  Vec6 d2 = Vec6::Zero();  ///< d2P/ds2
};

class LocalPath {
 public:
  enum class Kind : std::uint8_t { kHold, kLine, kHermite, kStream, kQuintic };
  /// Control points kept by a stream path (0.5 s at 500 Hz, enough for a playback delay of a few
  /// hundred ms); older ones are discarded behind s.
  static constexpr std::size_t kStreamCapacity = 256;

  LocalPath() noexcept { set_hold(Pose::Zero()); }

  void set_hold(const Pose& pose) noexcept;
  void set_line(const Pose& from, const Pose& to) noexcept;
  void set_hermite(const Pose& p0, const Vec6& m0, const Pose& p1, const Vec6& m1) noexcept;
  /// P(0) = p0, P'(0) = m0, P''(0) = c0, P(1) = p1, P'(1) = m1, P''(1) = c1 (C2 everywhere).
  void set_quintic(const Pose& p0, const Vec6& m0, const Vec6& c0, const Pose& p1, const Vec6& m1,
                   const Vec6& c1) noexcept;

  /// Starts a stream path at `start` heading for `first` (the first sample, which the caller appends
  /// next): control points 2 start - first and start, so that P(0) = start, P'(0) = first - start and
  /// P''(0) = 0. A regular tangent keeps the bounds near s = 0 meaningful (three copies of `start`
  /// would give P' ~ s^2 there). Both points get `start_time` [s].
  void set_stream(const Pose& start, const Pose& first, double start_time) noexcept;
  /// Appends a control point with its stream time [s]. False when the ring is full (one slot is always
  /// kept for close_stream()). Extends s_end() by one once four points exist.
  bool append(const Pose& pose, double time) noexcept;
  /// Removes the newest control point (a sample whose new segment failed a check). False if none.
  bool drop_last() noexcept;
  /// Closes the stream: one more control point makes the path end exactly on the last sample (with a
  /// regular tangent; the planner brings sdot to 0 there).
  void close_stream() noexcept;
  /// Undoes close_stream() (the planner tries the closing segment of each new sample). RT-safe.
  void reopen_stream() noexcept;
  /// Frees control points no longer needed behind parameter s (keeps the segment containing s).
  void discard_before(double s) noexcept;
  bool stream_closed() const noexcept { return closed_; }
  std::size_t stream_points() const noexcept { return count_; }
  std::size_t stream_free() const noexcept { return kStreamCapacity - 1 - count_; }  ///< room for append()
  /// Stream time of control point g (global index) [s].
  double point_time(std::int64_t g) const noexcept { return times_[slot(g)]; }
  std::int64_t first_point() const noexcept { return first_; }
  std::int64_t end_point() const noexcept { return first_ + static_cast<std::int64_t>(count_); }
  const Pose& point(std::int64_t g) const noexcept { return points_[slot(g)]; }

  Kind kind() const noexcept { return kind_; }
  double s_begin() const noexcept;  ///< smallest valid s
  double s_end() const noexcept;    ///< end of the known path (s is clamped into [s_begin, s_end])

  /// P, P', P'' at s (clamped into [s_begin(), s_end()]).
  void eval(double s, PathPoint& out) const noexcept;

 private:
  void push_point(const Pose& pose, double time) noexcept;
  std::size_t slot(std::int64_t g) const noexcept {
    return static_cast<std::size_t>(g % static_cast<std::int64_t>(kStreamCapacity));
  }

  Kind kind_ = Kind::kHold;
  Pose p0_ = Pose::Zero(), p1_ = Pose::Zero();
  Vec6 m0_ = Vec6::Zero(), m1_ = Vec6::Zero();
  Vec6 c0_ = Vec6::Zero(), c1_ = Vec6::Zero();  // quintic: end second derivatives
  // stream
  std::array<Pose, kStreamCapacity> points_{};
  std::array<double, kStreamCapacity> times_{};
  std::int64_t first_ = 0;   // global index of the oldest kept control point
  std::size_t count_ = 0;    // kept control points
  bool closed_ = false;
};

}  // namespace stewart::planner
