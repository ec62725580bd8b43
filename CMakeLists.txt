cmake_minimum_required(VERSION 3.25)
project(bihrt VERSION 0.1.0 DESCRIPTION "Ray tracing keyframe-animated meshes with BIHs" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakeDependentOption)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(embree 3 QUIET)

option(BIHRT_BUILD_APPS "Build the bihrt command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(BIHRT_BUILD_TESTS "Build the GoogleTest suite (run by ctest)" ${PROJECT_IS_TOP_LEVEL})
option(BIHRT_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(BIHRT_NATIVE "Compile for this machine's CPU (-march=native); off: portable x86-64" OFF)
option(BIHRT_WITH_EMBREE "Build the Intel Embree comparison backend" ${embree_FOUND})
option(BIHRT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
set(BIHRT_SANITIZE "" CACHE STRING
    "Build with sanitizers, as -fsanitize takes them: thread, or address,undefined (empty: none)")
if(DEFINED ENV{CI})
  set(bihrt_werror_default ON)
else()
  set(bihrt_werror_default OFF)
endif()
option(BIHRT_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on by default under CI)"
       ${bihrt_werror_default})

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(nlohmann_json 3 REQUIRED)
# tinygltf (Debian's libtinygltf-dev) is a header whose implementation the library compiles in
# one file of its own (src/io/tiny_gltf.cpp); only that file sees its code, with its warnings
# off, so that -Werror judges bihrt's code alone.
find_file(BIHRT_TINYGLTF_HEADER tiny_gltf.h REQUIRED)
set_source_files_properties(src/io/tiny_gltf.cpp PROPERTIES COMPILE_OPTIONS -w)
# `bihrt view` needs a window (SDL2) and its controls (Dear ImGui); without them the command
# is still there and says that this build has no viewer.
find_package(SDL2 QUIET)
pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
if(SDL2_FOUND AND IMGUI_FOUND)
  set(bihrt_viewer_default ON)
else()
  set(bihrt_viewer_default OFF)
endif()
option(BIHRT_WITH_VIEWER "Build the window of `bihrt view` (SDL2 and Dear ImGui)"
       ${bihrt_viewer_default})
# `bihrt render` started by mpirun shares its frames, or one frame's tiles, among the ranks
# (apps/bihrt/mpi/); the library never sees MPI. Only MPI's C interface is used, hence no C++
# bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI QUIET COMPONENTS CXX)
option(BIHRT_WITH_MPI "Share `bihrt render` among the ranks of mpirun (OpenMPI, MPICH)"
       ${MPI_CXX_FOUND})

# Warnings and machine flags are interface targets so that every target opts in the same way.
add_library(bihrt_warnings INTERFACE)
target_compile_options(bihrt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${BIHRT_WARNINGS_AS_ERRORS}>:-Werror>)
add_library(bihrt_machine INTERFACE)
if(BIHRT_NATIVE)
  target_compile_options(bihrt_machine INTERFACE -march=native)
endif()
if(BIHRT_SANITIZE)
  # Line tables are all a sanitizer's stack trace needs, at a fraction of the compile time of -g.
  add_compile_options(-fsanitize=${BIHRT_SANITIZE} -fno-omit-frame-pointer
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=${BIHRT_SANITIZE})
  # UndefinedBehaviorSanitizer only prints and carries on by default, so a test would pass
  # through undefined behaviour; aborting at the first report makes it fail the test.
  if(BIHRT_SANITIZE MATCHES "undefined|float-cast-overflow")
    add_compile_options(-fno-sanitize-recover=all)
  endif()
endif()

if(BIHRT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BIHRT_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation everywhere, the fuzzer's main() only in the fuzz targets.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The library: everything under src/ except the components with a target of their own (the
# Embree backend, the bench).
file(GLOB_RECURSE bihrt_sources CONFIGURE_DEPENDS src/*.cpp)
list(FILTER bihrt_sources EXCLUDE REGEX "/src/(embree|bench)/")
# The packet kernels are compiled for AVX2 and AVX-512 in files of their own and chosen at run
# time (include/bihrt/simd/isa.hpp), so one portable binary is fast on every x86-64 CPU.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(bihrt_packet_kernels ON)
else()
  set(bihrt_packet_kernels OFF)
  list(FILTER bihrt_sources EXCLUDE REGEX "/src/simd/packet_avx|/src/render/pixel_batches_avx")
endif()
add_library(bihrt STATIC ${bihrt_sources})
if(bihrt_packet_kernels)
  target_compile_definitions(bihrt PRIVATE BIHRT_HAVE_AVX2_KERNELS=1 BIHRT_HAVE_AVX512_KERNELS=1)
endif()
add_library(bihrt::bihrt ALIAS bihrt)
target_include_directories(bihrt PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bihrt PUBLIC Threads::Threads TBB::tbb
                            PRIVATE $<BUILD_INTERFACE:bihrt_warnings> $<BUILD_INTERFACE:bihrt_machine>
                                    $<BUILD_INTERFACE:PkgConfig::STB>
                                    $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# The watertight triangle test (watertight.hpp, inline in every consumer) is only watertight
# if a*b - c*d is rounded the same way on both triangles of an edge; a fused multiply-add
# breaks that symmetry and lets rays slip through shared edges. Hence no contraction, anywhere.
target_compile_options(bihrt PUBLIC -ffp-contract=off)
# Nothing reads errno after a math call; without it std::sqrt is one instruction instead of a
# branch to the library for negative inputs (every camera ray and normal is normalised).
target_compile_options(bihrt PUBLIC -fno-math-errno)
# Nothing enables floating-point traps either: without this the compiler may not divide, take
# a square root or compare in a vector lane where the source would not, so a loop with a
# choice in it (normalize()'s) vectorises only where the instruction set has masks (AVX-512),
# and the portable build's ray and shading loops stayed scalar. No value changes: it permits
# no reassociation and no assumption about NaNs, infinities or signed zeros.
target_compile_options(bihrt PUBLIC -fno-trapping-math)
set_target_properties(bihrt PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The bench of `bihrt bench` (playbacks, their table, JSON and chart, the machine's facts): a
# tool built on the library, not part of what a renderer links.
file(GLOB bihrt_bench_library_sources CONFIGURE_DEPENDS src/bench/*.cpp)
add_library(bihrt_bench STATIC ${bihrt_bench_library_sources})
add_library(bihrt::bench ALIAS bihrt_bench)
target_link_libraries(bihrt_bench PUBLIC bihrt
                                  PRIVATE $<BUILD_INTERFACE:bihrt_warnings> $<BUILD_INTERFACE:bihrt_machine>)
set_target_properties(bihrt_bench PROPERTIES EXPORT_NAME bench POSITION_INDEPENDENT_CODE ON)

if(BIHRT_WITH_EMBREE)
  find_package(embree 3 REQUIRED)
  file(GLOB bihrt_embree_sources CONFIGURE_DEPENDS src/embree/*.cpp)
  add_library(bihrt_embree STATIC ${bihrt_embree_sources})
  add_library(bihrt::embree ALIAS bihrt_embree)
  target_link_libraries(bihrt_embree PUBLIC bihrt embree
                                     PRIVATE bihrt_warnings bihrt_machine)
  target_compile_definitions(bihrt_embree PUBLIC BIHRT_WITH_EMBREE=1)
endif()

if(BIHRT_BUILD_APPS)
  add_subdirectory(apps/bihrt)
endif()
if(BIHRT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BIHRT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BIHRT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Installation: headers, the library and a package config for find_package(bihrt).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/bihrt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS bihrt bihrt_bench EXPORT bihrtTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT bihrtTargets NAMESPACE bihrt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bihrt)
configure_package_config_file(cmake/bihrtConfig.cmake.in ${PROJECT_BINARY_DIR}/bihrtConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bihrt)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bihrtConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bihrtConfig.cmake ${PROJECT_BINARY_DIR}/bihrtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bihrt)
