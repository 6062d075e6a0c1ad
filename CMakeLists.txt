cmake_minimum_required(VERSION 3.18)
project(ttgen VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Checking builds, each in its own tree (scripts/test-sanitizers, scripts/fuzz); both off by default.
# UBSan halts on the first error (-fno-sanitize-recover), so a report cannot scroll by unnoticed.
option(TTGEN_SANITIZE "build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TTGEN_FUZZ "build the libFuzzer target fuzz_model (needs clang: CXX=clang++-14)" OFF)
if(TTGEN_SANITIZE OR TTGEN_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TTGEN_FUZZ)
  # The library gets coverage instrumentation; only the fuzz target links libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# derive/: the symbolic pipeline, one file per stage.
add_library(ttgen_derive STATIC
  derive/model.cpp derive/kinematics.cpp derive/energies.cpp derive/rules.cpp
  derive/polynomial.cpp derive/equations.cpp derive/newton_euler.cpp derive/spatial.cpp derive/coriolis.cpp derive/progress.cpp derive/checks.cpp derive/derivation.cpp derive/program.cpp derive/factor_plan.cpp derive/emit.cpp
  derive/mjcf.cpp derive/evaluator.cpp)
target_include_directories(ttgen_derive PUBLIC derive)
target_link_libraries(ttgen_derive PUBLIC PkgConfig::GINAC Eigen3::Eigen yaml-cpp OpenSSL::Crypto)
target_compile_definitions(ttgen_derive PUBLIC TTGEN_TEMPLATE_DIR="${CMAKE_SOURCE_DIR}/templates")
target_compile_options(ttgen_derive PRIVATE -Wall -Wextra)

# runtime/: header-only, compiles against generated/.
add_library(ttgen_runtime INTERFACE)
target_include_directories(ttgen_runtime INTERFACE runtime generated)
target_link_libraries(ttgen_runtime INTERFACE Eigen3::Eigen)

# control_design/: host-side design of the runtime's gains (LQR; allocates and throws).
add_library(ttgen_control_design INTERFACE)
target_include_directories(ttgen_control_design INTERFACE control_design)
target_link_libraries(ttgen_control_design INTERFACE ttgen_runtime)

# experiments/: subcommands around the pipeline (MJCF export, closed-loop simulation, validation).
add_library(ttgen_experiments STATIC experiments/mjcf_command.cpp experiments/simulate.cpp experiments/compare.cpp
  experiments/trajectory.cpp experiments/torque_comparison.cpp experiments/report.cpp experiments/profile_file.cpp experiments/output_dir.cpp
  experiments/mujoco_model.cpp experiments/attitude.cpp experiments/attitude_simulate.cpp experiments/compiled_equations.cpp
  experiments/cache_command.cpp)
target_include_directories(ttgen_experiments PUBLIC experiments)
# The run-time compiled equations (compiled_equations.cpp) use this build's compiler unless $CXX.
set_source_files_properties(experiments/compiled_equations.cpp PROPERTIES
  COMPILE_DEFINITIONS TTGEN_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
target_link_libraries(ttgen_experiments PUBLIC ttgen_derive ttgen_runtime ttgen_control_design mujoco nlohmann_json::nlohmann_json
  Threads::Threads ${CMAKE_DL_LIBS})
target_compile_options(ttgen_experiments PRIVATE -Wall -Wextra)

# The committed copter's generated headers behind plain functions (attitude_plant.hpp), one large
# translation unit each: the tests' references and the benchmarks'; the product does not link them.
add_library(ttgen_committed_models STATIC experiments/attitude_plant.cpp experiments/attitude_ch3_model.cpp
  experiments/flight_plant.cpp experiments/flight_ch3_model.cpp experiments/flight_scaled_model.cpp)
target_link_libraries(ttgen_committed_models PUBLIC ttgen_experiments)
target_compile_options(ttgen_committed_models PRIVATE -Wall -Wextra)

# cli/: the ttgen program, above every layer (derive, experiments).
add_executable(ttgen cli/main.cpp)
target_link_libraries(ttgen PRIVATE ttgen_derive ttgen_experiments)

# The installed package (cmake --install): the program, its templates (found beside the program,
# wherever the prefix is moved), the runtime's headers, and find_package(ttgen) with the targets
# ttgen::ttgen, ttgen::runtime and the function ttgen_add_equations (cmake/ttgenConfig.cmake).
include(CMakePackageConfigHelpers)
install(TARGETS ttgen RUNTIME DESTINATION bin)
install(DIRECTORY runtime/ DESTINATION include/ttgen/runtime FILES_MATCHING PATTERN "*.hpp")
install(FILES templates/dynamics.hpp.mustache templates/dynamics.h.mustache templates/dynamics.c.mustache
        DESTINATION share/ttgen/templates)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ttgenConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES cmake/ttgenConfig.cmake ${CMAKE_BINARY_DIR}/ttgenConfigVersion.cmake DESTINATION lib/cmake/ttgen)

# bench/: Google Benchmark (build/bench_dynamics); not part of the test run.
find_package(benchmark REQUIRED)
add_executable(bench_dynamics bench/bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE ttgen_derive ttgen_runtime ttgen_experiments mujoco benchmark::benchmark)
target_compile_definitions(bench_dynamics PRIVATE TTGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(bench_closed_loop bench/bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE ttgen_committed_models)
target_compile_definitions(bench_closed_loop PRIVATE TTGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

enable_testing()
add_subdirectory(tests)

if(TTGEN_FUZZ)
  add_subdirectory(fuzz)
endif()
