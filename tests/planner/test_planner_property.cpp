// Property test on the paper's rig (count and seed from argv, see tests/support/property_args.hpp).
// One case = one random feasible target handed to the planner at a random moment (often while it is
// still moving: a retarget), followed by a random number of cycles; every fifth case runs to the end.
// Every row must satisfy test::check_row (no NaN, leg velocity never above the limit, leg acceleration
// above the limit only on cycles flagged infeasible, stroke never exceeded, pose on the current local
// path, leg velocity changing by at most one cycle of acceleration). Every move that is left to run
// must arrive exactly at its target. Infeasible cycles are counted, never hidden.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <random>

#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"
#include "support/property_args.hpp"

namespace stewart::planner {
namespace {

TEST(PlannerProperty, RandomTargetsAndRetargetsStayWithinLimits) {
  const auto& args = test::property_args();
  const auto& rig = test::planner_rig();
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uint64_t infeasible = 0, violations = 0, retargets = 0, arrivals = 0, rejected = 0, cycles = 0;
  for (int scaling = 0; scaling < 2; ++scaling) {
    PlannerConfig cfg = rig.config;
    cfg.velocity_scaling = scaling == 0 ? VelocityScaling::kPaper : VelocityScaling::kNone;
    Planner p(rig.kin, &rig.map, rig.regulation, cfg);
    ASSERT_TRUE(p.reset(rig.kin.geometry().neutral_pose));
    test::MotionChecker check(p);
    PlannerOutput prev, out;
    p.step(prev);
    check.add(prev);
    std::array<PlannerOutput, 400> history;
    std::size_t hist_n = 0;
    const std::uint64_t n = args.count / 2 + (scaling == 0 ? args.count % 2 : 0);
    for (std::uint64_t c = 0; c < n; ++c) {
      // A random feasible target near the current pose (0.02 .. 0.3 m, up to 6 deg) or anywhere.
      Pose target;
      std::string reason;
      for (int attempt = 0; attempt < 50; ++attempt) {
        target = u01(rng) < 0.3 ? test::random_pose(rng, rig.kin.geometry().neutral_pose) : prev.pose;
        if (target == prev.pose) {
          const double scale = 0.02 + 0.28 * u01(rng);
          for (int k = 0; k < 3; ++k) target[k] += scale * test::unit(rng);
          for (int k = 3; k < 6; ++k) target[k] += 0.1 * scale / 0.3 * test::unit(rng);
        }
        const auto checked = p.validate_move({target, u01(rng) < 0.3 ? 0.5 + 3.0 * u01(rng) : 0.0, c}, prev.pose);
        if (checked.ok()) {
          if (prev.sdot > 0) ++retargets;
          p.submit(checked.value);
          reason.clear();
          break;
        }
        reason = checked.reason;
      }
      if (!reason.empty()) continue;  // nothing feasible found from here this time
      const bool to_the_end = c % 5 == 4;
      const int rows = to_the_end ? 60000 : 20 + static_cast<int>(600 * u01(rng));
      for (int k = 0; k < rows; ++k) {
        const Status st = p.step(out);
        ASSERT_FALSE(is_error(st) && st != Status::kTargetRejected)
            << to_string(st) << " seed " << args.seed << " case " << c;
        const std::string why = check.add(out);
        history[hist_n++ % history.size()] = out;
        if (!why.empty()) {  // the cycles before the failure, to see how it came about
          for (std::size_t h = hist_n > history.size() ? hist_n - history.size() : 0; h < hist_n; ++h) {
            const PlannerOutput& o = history[h % history.size()];
            std::printf("t %.3f st %s s %.6f/%.1f sdot %.5f sddot %.4f o %.5f odot %.4f V+ %.4f vf %.4f a- %.4f a+ %.4f "
                        "acc %.3f path %u\n", o.time, to_string(o.status), o.s, o.s_end, o.sdot, o.sddot, o.o, o.odot,
                        o.bounds.V_plus, o.v_filter, o.bounds.a_minus, o.bounds.a_plus, o.acceleration_ratio, o.path_id);
          }
        }
        ASSERT_EQ(why, "") << "seed " << args.seed << " case " << c << " row " << k << " status "
                           << to_string(st) << " s " << out.s << " / " << out.s_end << " sdot " << out.sdot
                           << " sddot " << out.sddot << " a- " << out.bounds.a_minus << " a+ "
                           << out.bounds.a_plus << " v_filter " << out.v_filter << " prev sdot " << prev.sdot
                           << " end clamps " << p.counters().end_clamp_cycles << " guard "
                           << out.velocity_guarded;
        prev = out;
        if (st == Status::kTargetRejected) ++rejected;
        if (to_the_end && (st == Status::kFinished || st == Status::kIdle)) break;
      }
      if (to_the_end) {
        if (out.status == Status::kFinished) {
          EXPECT_LT((out.pose - target).cwiseAbs().maxCoeff(), 1e-9)
              << "seed " << args.seed << " case " << c << " did not arrive at its target";
          ++arrivals;
        } else {
          ADD_FAILURE() << "seed " << args.seed << " case " << c << " did not finish: " << to_string(out.status);
        }
      }
    }
    const PlannerCounters& k = p.counters();
    EXPECT_EQ(k.end_clamp_cycles, 0u) << "the end of a path was reached with speed";
    EXPECT_EQ(k.velocity_violation_cycles, 0u);
    EXPECT_LE(k.acceleration_violation_cycles, k.infeasible_cycles);
    infeasible += k.infeasible_cycles;
    violations += k.acceleration_violation_cycles;
    cycles += k.cycles;
  }
  std::printf("cases %llu, cycles %llu, retargets %llu, arrivals %llu, rejected at adoption %llu, infeasible "
              "cycles %llu, acceleration violations %llu\n",
              static_cast<unsigned long long>(args.count), static_cast<unsigned long long>(cycles),
              static_cast<unsigned long long>(retargets), static_cast<unsigned long long>(arrivals),
              static_cast<unsigned long long>(rejected), static_cast<unsigned long long>(infeasible),
              static_cast<unsigned long long>(violations));
  EXPECT_GT(retargets, args.count / 10);
}

}  // namespace
}  // namespace stewart::planner

STEWART_PROPERTY_MAIN()
