// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/workspace/workspace_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <thread>

#include "stewart/config/config_error.hpp"
#include "stewart/kinematics/condition_number.hpp"

namespace stewart {

const char* to_string(WorkspaceLevel level) noexcept {
  switch (level) {
    case WorkspaceLevel::kOutside:
      return "outside";
    case WorkspaceLevel::kReachable:
      return "reachable";
    case WorkspaceLevel::kTotalOrientation:
      return "total_orientation";
    case WorkspaceLevel::kRated:
      return "rated";
  }
  return "unknown";
}

namespace {

constexpr std::uint8_t kReachableBit = 1, kTotalBit = 2;
constexpr double kRad2Deg = 57.29577951308232;

/// The orientation samples of the range, as offsets added to the neutral pose's angles; the neutral
/// orientation comes first (most cells that fail, fail there already).
std::vector<Vec3> orientation_samples(const OrientationRange& range) {
  auto axis = [&](double max) {
    std::vector<double> v;
    if (max <= 0) return std::vector<double>{0.0};
    const int n = std::max(range.samples, 2);
    for (int k = 0; k < n; ++k) v.push_back(-max + 2 * max * k / (n - 1));
    return v;
  };
  std::vector<Vec3> out{Vec3::Zero()};
  for (double r : axis(range.roll_max))
    for (double p : axis(range.pitch_max))
      for (double y : axis(range.yaw_max)) {
        const Vec3 a(r, p, y);
        if (a.squaredNorm() > 0) out.push_back(a);
      }
  return out;
}

/// Per orientation sample: c_i = R B_i - A_i (so q_i = p + c_i) and the rotated platform joint axes.
struct SampleSet {
  std::vector<Vec3> angles;
  std::vector<std::array<Vec3, kLegs>> c;
  std::vector<std::array<Vec3, kLegs>> platform_axis;
};

SampleSet make_samples(const Kinematics& kin, const OrientationRange& range) {
  SampleSet s;
  s.angles = orientation_samples(range);
  const RigGeometry& g = kin.geometry();
  for (const Vec3& a : s.angles) {
    Pose x = g.neutral_pose;
    x.tail<3>() += a;
    const Mat3 R = rotation_matrix(x);
    std::array<Vec3, kLegs> c, pa;
    for (std::size_t i = 0; i < kLegs; ++i) {
      c[i] = R * g.platform_joints[i] - g.base_joints[i];
      pa[i] = R * kin.platform_joint_axis(i);
    }
    s.c.push_back(c);
    s.platform_axis.push_back(pa);
  }
  return s;
}

/// Why orientation sample o is infeasible at p; empty when it is feasible.
std::string infeasibility(const Kinematics& kin, const SampleSet& s, std::size_t o, const Vec3& p) {
  const LegLimits& lim = kin.limits();
  const double cos_max = std::cos(lim.joint_angle_max);
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 q = p + s.c[o][i];
    const double l = q.norm();
    if (l < lim.stroke_min) return fmt::format("leg {} at {:.4f} m < stroke_min {} m", i, l, lim.stroke_min);
    if (l > lim.stroke_max) return fmt::format("leg {} at {:.4f} m > stroke_max {} m", i, l, lim.stroke_max);
    if (lim.joint_angle_max > 0) {
      const Vec3 u = q / l;
      const double c = std::min(u.dot(kin.base_joint_axis(i)), u.dot(s.platform_axis[o][i]));
      if (c < cos_max) {
        return fmt::format("leg {} joint angle {:.2f} deg > {:.2f} deg", i,
                           std::acos(std::clamp(c, -1.0, 1.0)) * kRad2Deg, lim.joint_angle_max * kRad2Deg);
      }
    }
  }
  return {};
}

/// Reachable / total flags of one position: tests orientation samples until both answers are known.
static_assert(sizeof(std::array<Vec3, kLegs>) == 3 * kLegs * sizeof(double), "Vec3 arrays are read as plain doubles");

std::uint8_t classify_position(const Kinematics& kin, const SampleSet& s, const Vec3& pos) noexcept {
  // Plain scalars in the innermost loop (about 10^8 leg checks per map): as fast as the Eigen form when
  // optimised, and ~20x faster in the -O0 sanitizer build, whose tests build maps too.
  const LegLimits& lim = kin.limits();
  const double lo2 = lim.stroke_min * lim.stroke_min, hi2 = lim.stroke_max * lim.stroke_max;
  const bool joints = lim.joint_angle_max > 0;
  const double cos_max = std::cos(lim.joint_angle_max);
  const double px = pos.x(), py = pos.y(), pz = pos.z();
  bool any_ok = false, any_bad = false;
  for (std::size_t o = 0; o < s.c.size() && !(any_ok && any_bad); ++o) {
    const double* c = s.c[o][0].data();  // 6 contiguous Vec3
    bool ok = true;
    for (std::size_t i = 0; i < kLegs && ok; ++i) {
      const double qx = px + c[3 * i], qy = py + c[3 * i + 1], qz = pz + c[3 * i + 2];
      const double l2 = qx * qx + qy * qy + qz * qz;
      ok = l2 >= lo2 && l2 <= hi2;
      if (ok && joints) {
        const Vec3 u = Vec3(qx, qy, qz) / std::sqrt(l2);
        ok = u.dot(kin.base_joint_axis(i)) >= cos_max && u.dot(s.platform_axis[o][i]) >= cos_max;
      }
    }
    (ok ? any_ok : any_bad) = true;
  }
  std::uint8_t flags = 0;
  if (any_ok) flags |= kReachableBit;
  if (any_ok && !any_bad) flags |= kTotalBit;
  return flags;
}

// FNV-1a over the bytes of doubles and ints.
struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= b[k];
      h *= 1099511628211ull;
    }
  }
  void add(double v) { bytes(&v, sizeof v); }
  void add(int v) { bytes(&v, sizeof v); }
  void add(const Vec3& v) {
    for (int k = 0; k < 3; ++k) add(v[k]);
  }
};

constexpr char kMagic[8] = {'S', 'T', 'W', 'S', 'M', 'A', 'P', '1'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::uint32_t kEndianMark = 0x01020304u;

}  // namespace

std::uint64_t WorkspaceMap::fingerprint_of(const RigGeometry& g, const WorkspaceConfig& c) noexcept {
  Hasher h;
  h.add(kFormatVersion == 1 ? 1 : 0);
  for (const Vec3& a : g.base_joints) h.add(a);
  for (const Vec3& b : g.platform_joints) h.add(b);
  for (int k = 0; k < 6; ++k) h.add(g.neutral_pose[k]);
  h.add(g.limits.stroke_min);
  h.add(g.limits.stroke_max);
  h.add(g.limits.joint_angle_max);
  h.add(c.orientation.roll_max);
  h.add(c.orientation.pitch_max);
  h.add(c.orientation.yaw_max);
  h.add(c.orientation.samples);
  h.add(c.grid.min);
  h.add(c.grid.max);
  h.add(c.grid.resolution);
  h.add(static_cast<int>(c.rated.shape));
  h.add(c.rated.box_min);
  h.add(c.rated.box_max);
  h.add(c.rated.centre);
  h.add(c.rated.radius);
  h.add(c.rated.z_min);
  h.add(c.rated.z_max);
  return h.h;
}

WorkspaceMap WorkspaceMap::create(const Kinematics& kin, const WorkspaceConfig& config,
                                  const std::string& map_file) {
  if (!map_file.empty()) return load(map_file, kin, config);
  if (config.map_file.empty()) return build(kin, config);
  try {
    return load(config.map_file, kin, config);
  } catch (const ConfigError&) {
    throw;  // the rated-region check names its own key
  } catch (const std::exception& e) {
    throw ConfigError(config.map_file_source, e.what());
  }
}

WorkspaceMap WorkspaceMap::build(const Kinematics& kin, const WorkspaceConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  const GridSpec& g = config.grid;
  if (!(g.resolution > 0)) throw ConfigError(config.source, "grid.resolution must be > 0");
  WorkspaceMap map;
  map.grid_ = g;
  std::size_t total = 1;
  for (int k = 0; k < 3; ++k) {
    const double span = g.max[k] - g.min[k];
    if (!(span > 0))
      throw ConfigError(config.source, fmt::format("grid: max must exceed min on axis {}", "xyz"[k]));
    map.n_[k] = static_cast<int>(std::ceil(span / g.resolution - 1e-9));
    map.grid_.max[k] = g.min[k] + map.n_[k] * g.resolution;
    total *= static_cast<std::size_t>(map.n_[k]);
  }
  if (total > 50'000'000) {
    throw ConfigError(config.source,
                      fmt::format("grid of {} x {} x {} cells is too large (at most 5e7 cells)", map.n_[0],
                                  map.n_[1], map.n_[2]));
  }
  map.flags_.assign(total, 0);
  map.levels_.assign(total, 0);
  map.kappa_.assign(total, std::numeric_limits<float>::quiet_NaN());

  map.check_rated_region(config);  // before the expensive part
  const SampleSet samples = make_samples(kin, config.orientation);
  const RigGeometry& geo = kin.geometry();
  // z slices are independent: split them over the cores.
  auto work = [&](int z_begin, int z_end) {
    Mat6 J;
    LegVector l;
    for (int iz = z_begin; iz < z_end; ++iz)
      for (int iy = 0; iy < map.n_[1]; ++iy)
        for (int ix = 0; ix < map.n_[0]; ++ix) {
          const std::size_t idx = map.index(ix, iy, iz);
          const Vec3 p = map.cell_centre(ix, iy, iz);
          const std::uint8_t f = classify_position(kin, samples, p);
          map.flags_[idx] = f;
          map.levels_[idx] = static_cast<std::uint8_t>((f & kTotalBit) ? WorkspaceLevel::kTotalOrientation
                                                       : (f & kReachableBit) ? WorkspaceLevel::kReachable
                                                                             : WorkspaceLevel::kOutside);
          if (f & kReachableBit) {
            Pose x = geo.neutral_pose;
            x.head<3>() = p;
            kin.inverse(x, l);
            if (kin.within_stroke(l)) {
              kin.twist_jacobian(x, J);
              map.kappa_[idx] = static_cast<float>(condition_number(J));
            }
          }
        }
  };
  const unsigned hw = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  const int nthreads = static_cast<int>(std::min<unsigned>(hw, static_cast<unsigned>(map.n_[2])));
  std::vector<std::thread> threads;
  for (int t = 1; t < nthreads; ++t) {
    threads.emplace_back(work, map.n_[2] * t / nthreads, map.n_[2] * (t + 1) / nthreads);
  }
  work(0, map.n_[2] / nthreads);
  for (auto& t : threads) t.join();

  map.apply_rated(kin, config);
  map.fingerprint_ = fingerprint_of(geo, config);
  map.compute_stats(kin, config);
  map.stats_.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return map;
}

void WorkspaceMap::check_rated_region(const WorkspaceConfig& config) const {
  const RatedRegion& rated = config.rated;
  Vec3 lo, hi;
  if (rated.shape == RatedRegion::Shape::kBox) {
    lo = rated.box_min;
    hi = rated.box_max;
  } else {
    lo = Vec3(rated.centre.x() - rated.radius, rated.centre.y() - rated.radius, rated.z_min);
    hi = Vec3(rated.centre.x() + rated.radius, rated.centre.y() + rated.radius, rated.z_max);
  }
  if ((lo.array() < grid_.min.array()).any() || (hi.array() > grid_.max.array()).any()) {
    throw ConfigError(
        rated.source,
        fmt::format("rated region [{:.3f}, {:.3f}] x [{:.3f}, {:.3f}] x [{:.3f}, {:.3f}] m is not inside the "
                    "workspace grid [{:.3f}, {:.3f}] x [{:.3f}, {:.3f}] x [{:.3f}, {:.3f}] m",
                    lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), grid_.min.x(), grid_.max.x(),
                    grid_.min.y(), grid_.max.y(), grid_.min.z(), grid_.max.z()));
  }
  bool any = false;
  for (int iz = 0; iz < n_[2] && !any; ++iz)
    for (int iy = 0; iy < n_[1] && !any; ++iy)
      for (int ix = 0; ix < n_[0] && !any; ++ix) any = rated.contains(cell_centre(ix, iy, iz));
  if (!any) {
    throw ConfigError(
        rated.source,
        fmt::format("rated region contains no grid cell centre (grid resolution {} m)", grid_.resolution));
  }
}

void WorkspaceMap::apply_rated(const Kinematics& kin, const WorkspaceConfig& config) {
  const RatedRegion& rated = config.rated;
  std::size_t inside = 0, bad = 0;
  Vec3 first_bad = Vec3::Zero();
  for (int iz = 0; iz < n_[2]; ++iz)
    for (int iy = 0; iy < n_[1]; ++iy)
      for (int ix = 0; ix < n_[0]; ++ix) {
        const Vec3 p = cell_centre(ix, iy, iz);
        if (!rated.contains(p)) continue;
        ++inside;
        const std::size_t idx = index(ix, iy, iz);
        if (flags_[idx] & kTotalBit) {
          levels_[idx] = static_cast<std::uint8_t>(WorkspaceLevel::kRated);
        } else if (bad++ == 0) {
          first_bad = p;
        }
      }
  if (bad > 0) {
    const SampleSet samples = make_samples(kin, config.orientation);
    std::string why;
    for (std::size_t o = 0; o < samples.c.size() && why.empty(); ++o) {
      why = infeasibility(kin, samples, o, first_bad);
      if (!why.empty()) {
        const Vec3 a = samples.angles[o] * kRad2Deg;
        why = fmt::format(
            "where the orientation offset (roll, pitch, yaw) = ({:.2f}, {:.2f}, {:.2f}) deg is infeasible: "
            "{}",
            a.x(), a.y(), a.z(), why);
      }
    }
    throw ConfigError(
        rated.source,
        fmt::format("rated region is not inside the total-orientation workspace: {} of its {} grid cells "
                    "are not total-orientation, e.g. at ({:.3f}, {:.3f}, {:.3f}) m, {}",
                    bad, inside, first_bad.x(), first_bad.y(), first_bad.z(), why));
  }
}

void WorkspaceMap::compute_stats(const Kinematics& kin, const WorkspaceConfig& config) {
  WorkspaceStats s;
  s.cell_volume = grid_.resolution * grid_.resolution * grid_.resolution;
  double kmin = std::numeric_limits<double>::infinity(), kmax = 0, ksum = 0;
  std::size_t kn = 0;
  std::vector<std::size_t> total_cells;
  for (int iz = 0; iz < n_[2]; ++iz)
    for (int iy = 0; iy < n_[1]; ++iy)
      for (int ix = 0; ix < n_[0]; ++ix) {
        const std::size_t idx = index(ix, iy, iz);
        ++s.cells[levels_[idx]];
        const bool edge =
            ix == 0 || iy == 0 || iz == 0 || ix == n_[0] - 1 || iy == n_[1] - 1 || iz == n_[2] - 1;
        if (edge && (flags_[idx] & kReachableBit)) s.reachable_touches_boundary = true;
        if (!(flags_[idx] & kTotalBit)) continue;
        total_cells.push_back(idx);
        const double k = kappa_[idx];
        if (std::isfinite(k)) {
          kmin = std::min(kmin, k);
          kmax = std::max(kmax, k);
          ksum += k;
          ++kn;
        }
      }
  s.region_volume[3] = static_cast<double>(s.cells[3]) * s.cell_volume;
  s.region_volume[2] = s.region_volume[3] + static_cast<double>(s.cells[2]) * s.cell_volume;
  s.region_volume[1] = s.region_volume[2] + static_cast<double>(s.cells[1]) * s.cell_volume;
  if (kn > 0) {
    s.kappa_min = kmin;
    s.kappa_max = kmax;
    s.kappa_mean = ksum / static_cast<double>(kn);
  }
  // Distribution over the total-orientation workspace: at most 40000 (cell, orientation) samples, the
  // cells strided, each with an orientation drawn uniformly from the range by a fixed-seed generator
  // (so the same map always reports the same numbers).
  const std::size_t kMaxSamples = 40000;
  const std::size_t stride = std::max<std::size_t>(1, (total_cells.size() + kMaxSamples - 1) / kMaxSamples);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&state]() {  // splitmix64 -> [-1, 1)
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  };
  std::vector<double> kappas;
  Mat6 J;
  const OrientationRange& r = config.orientation;
  for (std::size_t k = 0; k < total_cells.size(); k += stride) {
    const std::size_t idx = total_cells[k];
    const int ix = static_cast<int>(idx % n_[0]);
    const int iy = static_cast<int>((idx / n_[0]) % n_[1]);
    const int iz = static_cast<int>(idx / (static_cast<std::size_t>(n_[0]) * n_[1]));
    Pose x = kin.geometry().neutral_pose;
    x.head<3>() = cell_centre(ix, iy, iz);
    x[3] += r.roll_max * uniform();
    x[4] += r.pitch_max * uniform();
    x[5] += r.yaw_max * uniform();
    kin.twist_jacobian(x, J);
    const double kappa = condition_number(J);
    if (std::isfinite(kappa)) kappas.push_back(kappa);
  }
  s.kappa_samples = kappas.size();
  if (!kappas.empty()) {
    std::sort(kappas.begin(), kappas.end());
    for (int k = 0; k < 10; ++k) {
      const double pos = WorkspaceStats::kPercentiles[k] / 100.0 * static_cast<double>(kappas.size() - 1);
      const auto lo = static_cast<std::size_t>(std::floor(pos));
      const std::size_t hi = std::min(lo + 1, kappas.size() - 1);
      s.kappa_percentile[k] = kappas[lo] + (kappas[hi] - kappas[lo]) * (pos - static_cast<double>(lo));
    }
  }
  stats_ = s;
}

WorkspaceLevel WorkspaceMap::classify(const Vec3& p) const noexcept {
  int i[3];
  for (int k = 0; k < 3; ++k) {
    const double f = (p[k] - grid_.min[k]) / grid_.resolution;
    if (!(f >= 0 && f < n_[k])) return WorkspaceLevel::kOutside;  // also NaN
    i[k] = static_cast<int>(f);
  }
  return static_cast<WorkspaceLevel>(levels_[index(i[0], i[1], i[2])]);
}

WorkspaceLevel WorkspaceMap::level(int ix, int iy, int iz) const noexcept {
  return static_cast<WorkspaceLevel>(levels_[index(ix, iy, iz)]);
}
bool WorkspaceMap::reachable(int ix, int iy, int iz) const noexcept {
  return flags_[index(ix, iy, iz)] & kReachableBit;
}
bool WorkspaceMap::total_orientation(int ix, int iy, int iz) const noexcept {
  return flags_[index(ix, iy, iz)] & kTotalBit;
}
float WorkspaceMap::kappa(int ix, int iy, int iz) const noexcept {
  return kappa_[index(ix, iy, iz)];
}

Vec3 WorkspaceMap::cell_centre(int ix, int iy, int iz) const noexcept {
  return grid_.min + grid_.resolution * Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
}

namespace {
template <class T>
void put(std::ofstream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void get(std::ifstream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof v);
}
}  // namespace

void WorkspaceMap::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write workspace map '" + path + "'");
  out.write(kMagic, sizeof kMagic);
  put(out, kFormatVersion);
  put(out, kEndianMark);
  put(out, fingerprint_);
  for (int k = 0; k < 3; ++k) put(out, n_[k]);
  out.write(reinterpret_cast<const char*>(flags_.data()), static_cast<std::streamsize>(flags_.size()));
  out.write(reinterpret_cast<const char*>(kappa_.data()),
            static_cast<std::streamsize>(kappa_.size() * sizeof(float)));
  if (!out) throw std::runtime_error("error writing workspace map '" + path + "'");
}

WorkspaceMap WorkspaceMap::load(const std::string& path, const Kinematics& kin,
                                const WorkspaceConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read workspace map '" + path + "'");
  char magic[8];
  in.read(magic, sizeof magic);
  std::uint32_t version = 0, endian = 0;
  std::uint64_t fp = 0;
  get(in, version);
  get(in, endian);
  get(in, fp);
  if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0 || version != kFormatVersion ||
      endian != kEndianMark) {
    throw std::runtime_error("'" + path + "' is not a stewartd workspace map (version 1)");
  }
  const std::uint64_t expected = fingerprint_of(kin.geometry(), config);
  if (fp != expected) {
    throw std::runtime_error(
        fmt::format("workspace map '{}' was built for another geometry or workspace config "
                    "(fingerprint {:016x}, expected {:016x}): rebuild it with stewart-kin "
                    "--write-map",
                    path, fp, expected));
  }
  WorkspaceMap map;
  map.grid_ = config.grid;
  std::size_t total = 1;
  for (int k = 0; k < 3; ++k) {
    get(in, map.n_[k]);
    const int n = static_cast<int>(
        std::ceil((config.grid.max[k] - config.grid.min[k]) / config.grid.resolution - 1e-9));
    if (!in || map.n_[k] != n) throw std::runtime_error("workspace map '" + path + "': grid size mismatch");
    map.grid_.max[k] = config.grid.min[k] + n * config.grid.resolution;
    total *= static_cast<std::size_t>(n);
  }
  map.flags_.resize(total);
  map.kappa_.resize(total);
  in.read(reinterpret_cast<char*>(map.flags_.data()), static_cast<std::streamsize>(total));
  in.read(reinterpret_cast<char*>(map.kappa_.data()), static_cast<std::streamsize>(total * sizeof(float)));
  if (!in || in.peek() != std::char_traits<char>::eof()) {
    throw std::runtime_error("workspace map '" + path + "' is truncated or has trailing data");
  }
  map.check_rated_region(config);
  map.levels_.resize(total);
  for (std::size_t i = 0; i < total; ++i) {
    const std::uint8_t f = map.flags_[i];
    if (f > 3 || f == kTotalBit) throw std::runtime_error("workspace map '" + path + "' is corrupt");
    map.levels_[i] = static_cast<std::uint8_t>((f & kTotalBit)       ? WorkspaceLevel::kTotalOrientation
                                               : (f & kReachableBit) ? WorkspaceLevel::kReachable
                                                                     : WorkspaceLevel::kOutside);
  }
  map.apply_rated(kin, config);
  map.fingerprint_ = fp;
  map.compute_stats(kin, config);
  map.stats_.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return map;
}

}  // namespace stewart
