find_package(GTest REQUIRED)
include(GoogleTest)

# Scenes, rays and hit comparisons the tests share, compiled once.
add_library(bihrt_test_support STATIC test_scenes.cpp strategy_checks.cpp)
target_link_libraries(bihrt_test_support PUBLIC bihrt GTest::gtest PRIVATE bihrt_warnings bihrt_machine)

# One executable per test file, so that each area builds and runs on its own.
# Files named embree_*_test.cpp need the Embree backend.
file(GLOB bihrt_test_sources CONFIGURE_DEPENDS *_test.cpp)
foreach(source IN LISTS bihrt_test_sources)
  get_filename_component(name ${source} NAME_WE)
  if(name MATCHES "^embree_" AND NOT BIHRT_WITH_EMBREE)
    continue()
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE bihrt_test_support GTest::gtest_main bihrt_warnings bihrt_machine)
  if(BIHRT_WITH_EMBREE)
    target_link_libraries(${name} PRIVATE bihrt_embree)
  endif()
  if(name STREQUAL "bench_test")
    target_link_libraries(${name} PRIVATE bihrt_bench)
  endif()
  if(TARGET bihrt_cli)
    # Tests of the command-line tool run the real executable.
    add_dependencies(${name} bihrt_cli)
    target_compile_definitions(${name} PRIVATE BIHRT_CLI_PATH="$<TARGET_FILE:bihrt_cli>")
  endif()
  if(BIHRT_WITH_VIEWER)
    # view_test runs the window where the build has one, and the error where it has none.
    target_compile_definitions(${name} PRIVATE BIHRT_WITH_VIEWER=1)
  endif()
  if(name STREQUAL "mpi_render_test" AND BIHRT_WITH_MPI)
    # It runs the tool under the mpirun that CMake found (MPIEXEC_EXECUTABLE-NOTFOUND if none:
    # the test then fails under CI and is skipped elsewhere).
    target_compile_definitions(${name} PRIVATE BIHRT_WITH_MPI=1
                                               BIHRT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  set(bihrt_test_timeout 300)
  if(name STREQUAL "builtin_strategy_test")
    # Every strategy against brute force on 50,000 rays of each built-in: the fairy alone takes
    # about 200 s on two quiet cores.
    set(bihrt_test_timeout 900)
  endif()
  if(name STREQUAL "bench_test")
    # bench_test runs `bihrt bench --quick` end to end: about 25 s on two busy cores, and past
    # 90 s beside other builds on the same two cores.
    set(bihrt_test_timeout 240)
  endif()
  if(BIHRT_SANITIZE)
    # Sanitized code runs several times slower (make asan: measured in README's Tests section).
    math(EXPR bihrt_test_timeout "${bihrt_test_timeout} * 3")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${bihrt_test_timeout})
endforeach()
