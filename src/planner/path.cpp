// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/path.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::planner {

void LocalPath::set_hold(const Pose& pose) noexcept {
  kind_ = Kind::kHold;
  p0_ = p1_ = pose;
  m0_ = m1_ = Vec6::Zero();
}

void LocalPath::set_line(const Pose& from, const Pose& to) noexcept {
  kind_ = Kind::kLine;
  p0_ = from;
  p1_ = to;
}

void LocalPath::set_hermite(const Pose& p0, const Vec6& m0, const Pose& p1, const Vec6& m1) noexcept {
  kind_ = Kind::kHermite;
  p0_ = p0;
  p1_ = p1;
  m0_ = m0;
  m1_ = m1;
}

void LocalPath::set_quintic(const Pose& p0, const Vec6& m0, const Vec6& c0, const Pose& p1, const Vec6& m1,
                            const Vec6& c1) noexcept {
  kind_ = Kind::kQuintic;
  p0_ = p0;
  p1_ = p1;
  m0_ = m0;
  m1_ = m1;
  c0_ = c0;
  c1_ = c1;
}

void LocalPath::set_stream(const Pose& start, const Pose& first, double start_time) noexcept {
  kind_ = Kind::kStream;
  first_ = 0;
  count_ = 0;
  closed_ = false;
  // B-spline point (C0 + 4 C1 + C2) / 6 = start, derivatives (C2 - C0) / 2 = first - start and
  // C0 - 2 C1 + C2 = 0 once C2 = first is appended.
  append(2.0 * start - first, start_time);
  append(start, start_time);
}

bool LocalPath::append(const Pose& pose, double time) noexcept {
  if (count_ + 1 >= kStreamCapacity) return false;  // the last slot is kept for close_stream()
  push_point(pose, time);
  return true;
}

void LocalPath::push_point(const Pose& pose, double time) noexcept {
  const std::int64_t g = end_point();
  points_[slot(g)] = pose;
  times_[slot(g)] = time;
  ++count_;
}

bool LocalPath::drop_last() noexcept {
  if (kind_ != Kind::kStream || count_ <= 3) return false;
  --count_;
  return true;
}

void LocalPath::close_stream() noexcept {
  if (kind_ != Kind::kStream || closed_ || count_ < 2) return;
  // One more point, the reflection of the one before the last sample L: the final segment then ends
  // exactly on L ((C + 4 L + 2 L - C) / 6) with a regular tangent L - C and zero P'', so the bounds stay
  // meaningful up to the end (the platform comes to rest there through sdot -> 0). append() keeps a
  // slot free for this point.
  const Pose last = point(end_point() - 1);
  const Pose before = point(end_point() - 2);
  push_point(2.0 * last - before, point_time(end_point() - 1));
  closed_ = true;
}

void LocalPath::reopen_stream() noexcept {
  if (kind_ != Kind::kStream || !closed_) return;
  --count_;
  closed_ = false;
}

void LocalPath::discard_before(double s) noexcept {
  if (kind_ != Kind::kStream) return;
  // Segment j uses points j .. j+3, so everything below floor(s) is no longer needed.
  const auto keep = static_cast<std::int64_t>(std::floor(std::max(s, 0.0)));
  while (first_ < keep && count_ > 4) {
    ++first_;
    --count_;
  }
}

double LocalPath::s_begin() const noexcept {
  return kind_ == Kind::kStream ? static_cast<double>(first_) : 0.0;
}

double LocalPath::s_end() const noexcept {
  switch (kind_) {
    case Kind::kHold:
      return 0.0;
    case Kind::kLine:
    case Kind::kHermite:
    case Kind::kQuintic:
      return 1.0;
    case Kind::kStream:
      return count_ >= 4 ? static_cast<double>(end_point() - 3) : static_cast<double>(first_);
  }
  return 0.0;
}

void LocalPath::eval(double s, PathPoint& out) const noexcept {
  s = std::clamp(s, s_begin(), s_end());
  switch (kind_) {
    case Kind::kHold:
      out.pose = p0_;
      out.d1.setZero();
      out.d2.setZero();
      return;
    case Kind::kLine:
      out.d1 = p1_ - p0_;
      out.pose = p0_ + s * out.d1;
      out.d2.setZero();
      return;
    case Kind::kHermite: {
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
      const double e00 = 12 * s - 6, e10 = 6 * s - 4, e01 = -12 * s + 6, e11 = 6 * s - 2;
      out.pose = h00 * p0_ + h10 * m0_ + h01 * p1_ + h11 * m1_;
      out.d1 = d00 * p0_ + d10 * m0_ + d01 * p1_ + d11 * m1_;
      out.d2 = e00 * p0_ + e10 * m0_ + e01 * p1_ + e11 * m1_;
      return;
    }
    case Kind::kQuintic: {
      // Quintic Hermite basis (values, first and second derivatives at both ends) and its derivatives.
      const double t = s, t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
      const double h0 = 1 - 10 * t3 + 15 * t4 - 6 * t5, h1 = t - 6 * t3 + 8 * t4 - 3 * t5;
      const double h2 = 0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5, h3 = 0.5 * t3 - t4 + 0.5 * t5;
      const double h4 = -4 * t3 + 7 * t4 - 3 * t5, h5 = 10 * t3 - 15 * t4 + 6 * t5;
      const double d0 = -30 * t2 + 60 * t3 - 30 * t4, d1 = 1 - 18 * t2 + 32 * t3 - 15 * t4;
      const double d2 = t - 4.5 * t2 + 6 * t3 - 2.5 * t4, d3 = 1.5 * t2 - 4 * t3 + 2.5 * t4;
      const double d4 = -12 * t2 + 28 * t3 - 15 * t4, d5 = 30 * t2 - 60 * t3 + 30 * t4;
      const double e0 = -60 * t + 180 * t2 - 120 * t3, e1 = -36 * t + 96 * t2 - 60 * t3;
      const double e2 = 1 - 9 * t + 18 * t2 - 10 * t3, e3 = 3 * t - 12 * t2 + 10 * t3;
      const double e4 = -24 * t + 84 * t2 - 60 * t3, e5 = 60 * t - 180 * t2 + 120 * t3;
      out.pose = h0 * p0_ + h1 * m0_ + h2 * c0_ + h3 * c1_ + h4 * m1_ + h5 * p1_;
      out.d1 = d0 * p0_ + d1 * m0_ + d2 * c0_ + d3 * c1_ + d4 * m1_ + d5 * p1_;
      out.d2 = e0 * p0_ + e1 * m0_ + e2 * c0_ + e3 * c1_ + e4 * m1_ + e5 * p1_;
      return;
    }
    case Kind::kStream: {
      if (count_ < 4) {  // nothing known beyond the start: the start pose, control point 1 (point 0 is
                         // its reflection through the start, not a pose the platform may be sent to)
        out.pose = points_[slot(count_ >= 2 ? first_ + 1 : first_)];
        out.d1.setZero();
        out.d2.setZero();
        return;
      }
      auto j = static_cast<std::int64_t>(std::floor(s));
      j = std::clamp(j, first_, end_point() - 4);
      const double t = s - static_cast<double>(j), t2 = t * t, t3 = t2 * t, u = 1 - t;
      const Pose& c0 = point(j);
      const Pose& c1 = point(j + 1);
      const Pose& c2 = point(j + 2);
      const Pose& c3 = point(j + 3);
      // Uniform cubic B-spline basis and its derivatives.
      out.pose = (u * u * u * c0 + (3 * t3 - 6 * t2 + 4) * c1 + (-3 * t3 + 3 * t2 + 3 * t + 1) * c2 + t3 * c3) / 6.0;
      out.d1 = (-u * u * c0 + (3 * t2 - 4 * t) * c1 + (-3 * t2 + 2 * t + 1) * c2 + t2 * c3) / 2.0;
      out.d2 = u * c0 + (3 * t - 2) * c1 + (1 - 3 * t) * c2 + t * c3;
      return;
    }
  }
}

}  // namespace stewart::planner
