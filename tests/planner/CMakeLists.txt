# Planner tests: bounds generator, scaling filter, paths, the planner (deterministic, property,
# no-allocation) and the step benchmark.
add_executable(test_planner_units test_bounds.cpp test_scaling_filter.cpp test_path.cpp test_planner_config.cpp)
target_link_libraries(test_planner_units PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_planner_units)

add_executable(test_planner test_planner.cpp test_planner_limits.cpp test_planner_jerk.cpp test_braking_profile.cpp
                            test_planner_stream_braking.cpp
                            planner_fixture.cpp motion_checker.cpp)
target_compile_definitions(test_planner PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STEWART_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(test_planner PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_planner)

add_executable(test_planner_property test_planner_property.cpp planner_fixture.cpp motion_checker.cpp)
target_compile_definitions(test_planner_property PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STEWART_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(test_planner_property PRIVATE stewart::core stewart::test_support stewart::warnings)
# 10^4 cases take ~2 min in a release build; a Debug ASan build runs them ~100x slower, so it runs a tenth
# (with STEWART_PROPERTY_SCALE=0.1: 100 cases, ~5 min there) to stay well inside the time-out.
if(STEWART_SANITIZE)
  stewart_add_property_test(test_planner_property 1000)
else()
  stewart_add_property_test(test_planner_property 10000)
endif()
set_tests_properties(test_planner_property PROPERTIES TIMEOUT 1200)

# stewart-plan on its example target files: runs, and reports no limit violations.
foreach(example moves.yaml stream.csv)
  add_test(NAME stewart_plan_${example}
           COMMAND stewart-plan -c ${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml
                   -t ${PROJECT_SOURCE_DIR}/tools/stewart-plan/examples/${example})
  set_tests_properties(stewart_plan_${example} PROPERTIES
    PASS_REGULAR_EXPRESSION "0 cycles above, 0 infeasible cycles" FAIL_REGULAR_EXPRESSION "rejected  |NUMERICAL")
endforeach()
# ... and with a jerk limit on the moves (every commanded length within all three limits).
add_test(NAME stewart_plan_moves_jerk
         COMMAND stewart-plan -c ${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml
                 -t ${PROJECT_SOURCE_DIR}/tools/stewart-plan/examples/moves.yaml --jerk 5)
set_tests_properties(stewart_plan_moves_jerk PROPERTIES
  PASS_REGULAR_EXPRESSION "limit 5 m/s\\^3; finite differences of the commanded lengths\\), 0 cycles above, 0 with empty"
  FAIL_REGULAR_EXPRESSION "rejected  |NUMERICAL|[1-9][0-9]* infeasible cycles|[1-9][0-9]* cycles above")

# ... and judged from its CSV alone (the commanded lengths' differences against all three limits).
add_test(NAME stewart_plan_moves_jerk_csv
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_plan_csv_jerk.sh $<TARGET_FILE:stewart-plan>
                 ${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml
                 ${PROJECT_SOURCE_DIR}/tools/stewart-plan/examples/moves.yaml 5 0.2 0.6)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(bench_planner bench_planner.cpp planner_fixture.cpp)
  target_compile_definitions(bench_planner PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STEWART_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  target_link_libraries(bench_planner PRIVATE stewart::core stewart::test_support benchmark::benchmark stewart::warnings)
endif()

# Jerk-limited filter, third-order braking and jerk bounds (random cases take --count / --seed).
add_executable(test_jerk test_jerk_filter.cpp test_jerk_bounds.cpp)
target_compile_definitions(test_jerk PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_jerk PRIVATE stewart::core stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_jerk 2000)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(bench_jerk_filter bench_jerk_filter.cpp)
  target_link_libraries(bench_jerk_filter PRIVATE stewart::core benchmark::benchmark stewart::warnings)
endif()

# Regressions found by the full-count property runs, replayed alone (PLANNER_CASE picks the case; each
# case draws from its own seeded generator, so it replays exactly):
#   seed 1 case 742: a cut-off follow stream whose last sample lay behind a stroke dip (reached through
#     the neutral pose now);
#   seed 20261216 case 23027: a closed path-mode stream whose closing segment left the stroke (the length
#     guard held it short of its end for ever; such a sample is refused now);
#   seed 20261223 case 2254: a path-mode stream whose every sample left the stroke: the refused first
#     sample stayed in the stream ring (which cannot drop it) and closing the stream ended the path on it,
#     past the stroke, so the guard held the platform short of it for ever (a first sample is checked
#     before the stream starts now);
#   seed 20261223 case 61617: a closed follow stream whose last blend dipped below stroke_min between
#     two of its nine checked points (the guard held the platform at the stroke for ever; the stroke
#     check judges the legs between the points now); then its blend towards the last sample, begun on
#     a detour through the neutral pose, carried the platform 0.176 rad past the neutral pitch (a detour
#     blend stays within the box of its start, the neutral pose and the sample now);
#   seed 20261223 case 14783: a chain of 7 targets with a 12.5 m/s^3 jerk limit that never came to rest
#     (the jerk-limited stop's ramp-down was planned at the wrong rate);
#   seed 7 chain case 2663 (8 targets, 4.06 m/s^3): the speed above a V+ that fell along a blend faster
#     than the deceleration bound let it follow (|a| 166.7 times the limit on one row; with the cap
#     window of the longest slow-down's reach the case needs no second-order step now);
#   seed 7 stream case 2833 (follow mode, 46.6 Hz, 26.4 m/s^3): a blend's speed-up that the jerk bounds
#     could not bring down ran over the braking curve before V+ here was reached (|a| 8.3 times the
#     limit; the blend start checks keep it off that state now);
#   seed 20261213 chain case 5723 (5 targets, 7.52 m/s^3): the same over a falling V+ (|a| 126 times
#     the limit without the second-order step onto the braking curve of the caps ahead).
#   seed 20261223 chain cases 17683 (4 targets, 22.7 m/s^3) and 33301 (5 targets, 41.1 m/s^3): the
#     second-order landing onto the end of a move begun too late, where the deceleration bound
#     narrowed towards the end by more than the look-out's share of the bound here (|a| 6.4 and 9.8
#     times the limit; the look-out starts from the bound at rest at the end of the path now).
#   seed 20261223 chain case 80066 (4 rapid targets, 2.95 m/s^3): a speed-up whose s'' was held by
#     the curvature here only, on a path curving eightfold ahead: the bounds in s''' closed, the speed
#     ran past V+ and the guard held the length still (|a| 166.7 times the limit; the speed-up's
#     curvature is the largest over the way a slow-down takes now).
#   seed 20261223 stream cases 3595 (11.8 Hz, 7.13 m/s^3), 18294, 26997, 30193, 61593, 68433, 68576
#     and 90485: jerk-limited follow streams whose follow braking reached zero speed before zero
#     acceleration (3595: at s'' = -20, |j| 4.95 times the limit on the flagged row), where the checker
#     finds a next length within all three limits (far ahead on the blend, where it comes back within
#     the jerk window: s 0.44-0.58 against the guard's range of two velocity windows). The stop planned
#     its rise rate at s'' = a-, which it never reaches (j+ there was 4 % of the rate at s''), and, once
#     below the margin's rise curve, fell deeper first and rode the full rise curve with no reserve
#     (the stop's s'' range ends at its peak deceleration now, and such a stop rises at once);
#   seed 20261223 stream case 76106 (follow mode, 7.7 times the limits, 0.65 m/s^3): the blend after
#     the stream leads 0.055 m out of the envelope of the samples before the follow braking begins
#     (at s'' = +0.07), and the stop, taking its fall rate at s'' = a- (0.034 against 0.35 1/s^3 over
#     its own s'' range), sped up on from s' 0.055 to 0.072 and ran 0.108 m out (0.1 m allowed; 0.089 m
#     now).
#   seed 7 chain case 7 (4 rapid targets, 1.56 m/s^3): a move's stop onto its end planned its rise
#     rate at s'' = a-, which it never reaches (j+ there a fiftieth of the rate at s''): it fell deeper
#     than planned, rode the full rise curve and ran into the end (5 flagged rows, |j| 89 times the
#     limit; replayed with no flagged row allowed).
#   seed 7 stream case 424 (path mode, 946 Hz, 10.6 m/s^3, cut off) and seed 20261213 stream case 2822
#     (path mode, 792 Hz, 2.27 m/s^3, stopped), with jerk-limited path streams: a stop reached zero speed
#     with the leg accelerations not zero, where no next length near s_k keeps the jerk; the checker's
#     lies past a turn of the path back along itself (16 and 4.4 in s ahead, where the path comes back
#     through the pose the platform is at; the guard searched 3.5 ahead and looked no further). The
#     guard marches along the path for such a return now.
#   seed 20261223 stream cases 48427 (follow mode, 786 Hz, 6.0 m/s^3) and 61684 (follow mode, 12.3 Hz,
#     16.5 m/s^3): flagged on the jerk where the checker finds a next length within all three limits,
#     found by the 10^5 run; the guard's march finds it (no flagged row left in either).
#   seed 20261213 stream cases 3080, 6325, 6396 (path mode, no jerk limit, 10-28 Hz): braking onto the
#     end of a known path began late (6396: a- narrowed from 115 to 35 1/s^2 over the last 0.48 of s,
#     falling in every node interval of the braking profile, which read each interval at its start;
#     |a| 2.8-4.5 times the limit on a flagged row; the checker fails such a
#     row where the path up to it was known when the speed last rose). A second-order stream profile
#     brakes over an interval with the smallest deceleration of its start, middle and end now (6396
#     fails without it; 3080 and 6325 also pass with the landing rules below alone).
#   seed 20261213 stream cases 9313, 9923 and seed 7 stream case 1375 (path mode, no jerk limit, 33-197
#     Hz): a path that hardly moves the legs near its end (a+ 10^4-10^5 1/s^2) landed in two periods
#     with a0 > 0, leaping far above the speed bound (5 -> 297 1/s), to a state whose bounds at s_k+1
#     were infeasible (|a| 1.02-1.08 times the limit on the last row); the landing checks its second
#     acceleration at s_k+1 too now.
#   seed 20261223 stream cases 2483 (path mode, 557 Hz, stopped) and 2298 (path mode, 30 Hz, samples
#     at the start pose: a path that moves no leg): 2483 landed from s' = 5 with a0 = +1.5e5 1/s^2 to
#     s' = 297.5 at s_k+1, where V+ was 192 (|a| 1.05 times the limit on the last row); a landing that
#     speeds up stays within V+ at s_k+1 now. 2298 never moves without the landing's leap (its
#     profile holds s' at 0): bounding the leap by the filter's speed bound instead left it streaming
#     at s = 0 for ever.
# One case of a property run replayed alone: ctest test_planner_property_case_<seed>_<case>.
# MAX_FLAGGED <n> caps its flagged rows (PLANNER_MAX_FLAGGED); JERK_PATH_STREAMS draws the path-mode
# streams jerk-limited too (PLANNER_JERK_PATH_STREAMS=1; the property test's default).
function(stewart_add_property_case seed case count filter labels)
  cmake_parse_arguments(PARSE_ARGV 5 arg "JERK_PATH_STREAMS" "MAX_FLAGGED" "")
  add_test(NAME test_planner_property_case_${seed}_${case}
           COMMAND test_planner_property --count=${count} --seed=${seed} --gtest_filter=${filter})
  set(env PLANNER_CASE=${case})
  if(DEFINED arg_MAX_FLAGGED)
    list(APPEND env PLANNER_MAX_FLAGGED=${arg_MAX_FLAGGED})
  endif()
  if(arg_JERK_PATH_STREAMS)
    list(APPEND env PLANNER_JERK_PATH_STREAMS=1)
  endif()
  set_tests_properties(test_planner_property_case_${seed}_${case} PROPERTIES ENVIRONMENT "${env}"
                       LABELS "${labels}")
endfunction()
stewart_add_property_case(1 742 1000 *Streams* property)
stewart_add_property_case(20261216 23027 100000 *Streams* property)
stewart_add_property_case(20261223 2254 100000 *Streams* property)
stewart_add_property_case(20261223 61617 100000 *Streams* property)
stewart_add_property_case(20261223 14783 100000 *Chains* property)
stewart_add_property_case(7 2663 2664 *Chains* property)
stewart_add_property_case(7 2833 2834 *Streams* property)
stewart_add_property_case(20261213 5723 5724 *Chains* property)
stewart_add_property_case(20261223 17683 17684 *Chains* property)
stewart_add_property_case(20261223 33301 33302 *Chains* property)
stewart_add_property_case(20261223 3595 3596 *Streams* property)
stewart_add_property_case(20261223 18294 18295 *Streams* property)
stewart_add_property_case(20261223 26997 26998 *Streams* property)
stewart_add_property_case(20261223 30193 30194 *Streams* property)
stewart_add_property_case(20261223 61593 61594 *Streams* property)
stewart_add_property_case(20261223 68433 68434 *Streams* property)
stewart_add_property_case(20261223 68576 68577 *Streams* property)
stewart_add_property_case(20261223 90485 90486 *Streams* property)
stewart_add_property_case(20261223 76106 76107 *Streams* property)
stewart_add_property_case(20261223 80066 80067 *Chains* property)
stewart_add_property_case(7 7 8 *Chains* property MAX_FLAGGED 0)
stewart_add_property_case(7 424 425 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 2822 2823 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261223 48427 48428 *Streams* property MAX_FLAGGED 0)
stewart_add_property_case(20261223 61684 61685 *Streams* property MAX_FLAGGED 0)
stewart_add_property_case(20261213 3530 3531 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 3989 3990 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 7425 7426 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 7827 7828 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 8236 8237 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 8570 8571 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 2784 2785 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 7150 7151 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 8755 8756 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 3643 3644 *Streams* property JERK_PATH_STREAMS)
stewart_add_property_case(20261213 3080 3081 *Streams* property)
stewart_add_property_case(20261213 6325 6326 *Streams* property)
stewart_add_property_case(20261213 6396 6397 *Streams* property)
stewart_add_property_case(20261213 9313 9314 *Streams* property)
stewart_add_property_case(20261213 9923 9924 *Streams* property)
stewart_add_property_case(7 1375 1376 *Streams* property)
stewart_add_property_case(20261223 2298 2299 *Streams* property)
stewart_add_property_case(20261223 2483 2484 *Streams* property)
# Seed 20261223 second-order path streams 408, 55006 and 61129 (514-985 Hz, s moving 0.7-1.6 per
# period): the filter's speed bound read the braking profile only half a period beyond s_k+1, past a
# valley of the caps that s_k+1 lay in, and the platform arrived in it above V+ with empty bounds (|a|
# 1.39-1.52 times the limit on a flagged row of a known path); it now reads the smallest limit over that
# window (docs/planner.md, "Braking onto a known stream path").
stewart_add_property_case(20261223 408 409 *Streams* "property")
stewart_add_property_case(20261223 55006 55007 *Streams* "property")
stewart_add_property_case(20261223 61129 61130 *Streams* "property")
# Seed 20261223 jerk path stream 93287 (592 Hz, 0.22x, 10.2 m/s^3, closed): the end moved on past a wall
# of V+, and one period across the braking curve left no room to brake onto it, |a| 1.0098 times the
# limit on a flagged row (docs/jerk.md, "Path-mode streams", item 13).
stewart_add_property_case(20261223 93287 93288 *Streams* "property")
# Seed 20261223 jerk path stream 28100 (432 Hz, 3.9x, 1.95 m/s^3): a second-order landing through a wall
# of V+ between its look-out points, |a| 2.14 times the limit on a flagged row (docs/jerk.md, "Path-mode
# streams", item 12).
stewart_add_property_case(20261223 28100 28101 *Streams* "property")
# Seed 20261223 jerk path streams 5613, 17065, 47898, 52921, 53092 and 82222 (|a| up to 7.4 times the
# limit on flagged rows): the landing's look-out held the constant stop below the jerk caps too and did
# not begin (docs/jerk.md, "Path-mode streams", items 12 and 13).
stewart_add_property_case(20261223 5613 5614 *Streams* "property")
stewart_add_property_case(20261223 17065 17066 *Streams* "property")
stewart_add_property_case(20261223 47898 47899 *Streams* "property")
stewart_add_property_case(20261223 52921 52922 *Streams* "property")
stewart_add_property_case(20261223 53092 53093 *Streams* "property")
stewart_add_property_case(20261223 82222 82223 *Streams* "property")
# Seed 20261223 second-order path stream 83732 (950 Hz, s moving 1.3 per period): the step, braking with
# a- where its period begins, fell behind a profile whose deceleration grew by 40 % along that travel,
# and met a wall of V+ above it (|a| 1.33 times the limit on a flagged row of a known path) where the
# profile braked with each interval's own deceleration; each interval also brakes within the path's
# deceleration up to 1.5 periods of the step's travel before it
# (docs/planner.md, "Braking onto a known stream path").
stewart_add_property_case(20261223 83732 83733 *Streams* "property")
# Seed 20261224 jerk follow stream 4819 (13.6 Hz, 0.15x, 1.05 m/s^3): its follow braking planned its rise
# with the jerk bounds at speed only, and the speed reached zero with s'' at -2.3, flagged where a next
# length existed (docs/jerk.md, "In Planner::step", item 2).
stewart_add_property_case(20261224 4819 4820 *Streams* "property")
# Seed 7 jerk path stream 1999 (121 Hz, 0.36x, 45 m/s^3): the commanded-length guard's leap across a
# turn of the legs was read as s' 248, |a| 1.457 times the limit (docs/jerk.md, "Path-mode streams", item 14).
stewart_add_property_case(7 1999 2000 *Streams* "property")
# Seed 20261223 jerk path stream 68638 (188 Hz, 0.12x, 2.3 m/s^3, stopped): after the guard's leap across a
# turn (item 14) its filter stopped onto a target behind it with the a- corner's narrow j+, and the speed
# reached zero with s'' at -361, flagged where a next length existed (docs/jerk.md, "Path-mode streams",
# item 15).
stewart_add_property_case(20261223 68638 68639 *Streams* "property")
# Seed 20261213 jerk follow stream 1604 (261 Hz, 0.95x, 5.55 m/s^3, cut off): with 4819's fix it reaches the
# end of a blend with a round-off speed, and a second-order landing begun there never arrived (docs/jerk.md,
# "In Planner::step", item 4a).
stewart_add_property_case(20261213 1604 1605 *Streams* "property")
# Seed 20261226 jerk path stream 3938 (89.5 Hz, 1.41x, 1.38 m/s^3, closed): after a return under the braking
# curve the guard's jerk window took back half its deceleration, and the guarded state had no room left for
# the second-order landing onto the last sample: |a| 1.21 times the limit (docs/jerk.md, "Path-mode streams",
# item 16).
stewart_add_property_case(20261226 3938 3939 *Streams* "property")
# Seed 20261226 second-order path stream 3431 (728 Hz, 1.07x, 0.12 s): |a| 1.25 times the limit on a flagged
# row braking onto a known path (117 cycles) before each stream profile interval also braked within the
# deceleration behind it; with that look-back it runs 126 cycles with no flagged row (docs/planner.md,
# "Braking onto a known stream path").
stewart_add_property_case(20261226 3431 3432 *Streams* "property")
