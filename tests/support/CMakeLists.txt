# Shared test helpers: property-test arguments (--count, --seed) and the allocation counter.
add_library(stewart_test_support STATIC property_args.cpp allocation_counter.cpp)
add_library(stewart::test_support ALIAS stewart_test_support)
target_include_directories(stewart_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(stewart_test_support PUBLIC GTest::gtest PRIVATE stewart::warnings)

# stewart_add_property_test(<target> <count>): registers a gtest property binary with ctest as
#   <target> --count=<count * STEWART_PROPERTY_SCALE> --seed=<STEWART_PROPERTY_SEED>
# The binary links stewart::test_support and uses stewart::test::property_args().
set(STEWART_PROPERTY_SEED 20261213 CACHE STRING "Seed for property tests run by ctest")
function(stewart_add_property_test target count)
  # integer part of count * scale, at least 100
  execute_process(COMMAND awk "BEGIN { n = int(${count} * ${STEWART_PROPERTY_SCALE}); if (n < 100) n = 100; print n }"
                  OUTPUT_VARIABLE scaled OUTPUT_STRIP_TRAILING_WHITESPACE)
  add_test(NAME ${target} COMMAND ${target} --count=${scaled} --seed=${STEWART_PROPERTY_SEED})
  set_tests_properties(${target} PROPERTIES LABELS "property")
endfunction()
