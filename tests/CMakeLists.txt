# Tests: known answers and cross-checks, one binary per layer. Benchmarks live beside them
# but are not tests (./stewie bench runs them).
include(GoogleTest)

function(stewie_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE stewie_studies GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE STEWIE_SOURCE_DIR="${STEWIE_ROOT}"
                                             STEWIE_BINARY="$<TARGET_FILE:stewie>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

stewie_test(geometry_test geometry/mass_properties_test.cpp)
stewie_test(dynamics_test dynamics/kinematics_test.cpp)
stewie_test(loads_test loads/quasi_static_test.cpp)
stewie_test(studies_test studies/config_errors_test.cpp studies/report_test.cpp)
add_dependencies(studies_test stewie)

add_executable(stewie_bench benchmarks/quasi_static_bench.cpp)
target_link_libraries(stewie_bench PRIVATE stewie_studies benchmark::benchmark)
