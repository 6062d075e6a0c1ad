find_package(GTest REQUIRED)
include(GoogleTest)

# Under the sanitizers the test binaries are listed when ctest runs them (DISCOVERY_MODE PRE_TEST),
# not at build time: listing runs the binary, and it must run with the ASan/LSan/UBSan options
# scripts/test-sanitizers exports (the leak suppressions), which a build step does not see.
set(ttgen_discovery_mode "")
if(TTGEN_SANITIZE OR TTGEN_FUZZ)
  set(ttgen_discovery_mode DISCOVERY_MODE PRE_TEST)
endif()

# Every test compiles its run-time equations into one cache of the build tree (shared, so each
# model is compiled once a run of the suite; never the user's own cache).
set(ttgen_test_environment "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache")

# One test binary per stage or concern; each links the derive library.
function(ttgen_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE ttgen_derive ttgen_runtime ttgen_control_design GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/experiments)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TTGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${ttgen_discovery_mode}
    PROPERTIES TIMEOUT 600 ENVIRONMENT "${ttgen_test_environment}")
endfunction()

ttgen_test(test_independent)
ttgen_test(test_lqr)
ttgen_test(test_mujoco)
target_link_libraries(test_mujoco PRIVATE ttgen_experiments)
# Deep trees the tests derive: spatial chains from the generator (scripts/chain-model).
set(TTGEN_CHAIN_DIR ${CMAKE_BINARY_DIR}/chains)
foreach(links 5 12 30)
  add_custom_command(OUTPUT ${TTGEN_CHAIN_DIR}/chain${links}.yaml
    COMMAND ${CMAKE_COMMAND} -E make_directory ${TTGEN_CHAIN_DIR}
    COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/chain-model ${links} --out ${TTGEN_CHAIN_DIR}/chain${links}.yaml
    DEPENDS ${CMAKE_SOURCE_DIR}/scripts/chain-model)
  list(APPEND TTGEN_CHAINS ${TTGEN_CHAIN_DIR}/chain${links}.yaml)
endforeach()
add_custom_target(ttgen_chain_models DEPENDS ${TTGEN_CHAINS})
ttgen_test(test_tree)
add_dependencies(test_mujoco ttgen_chain_models)
add_dependencies(test_tree ttgen_chain_models)
foreach(t test_mujoco test_tree)
  target_compile_definitions(${t} PRIVATE TTGEN_CHAIN_DIR="${TTGEN_CHAIN_DIR}")
endforeach()
ttgen_test(reference_dynamics_selftest)
ttgen_test(test_thesis_ch3)
ttgen_test(test_rules)
ttgen_test(test_checks)
ttgen_test(test_identities)
ttgen_test(test_polynomial)
ttgen_test(test_factor_plan)
ttgen_test(test_control)
ttgen_test(test_compare)
target_link_libraries(test_compare PRIVATE ttgen_experiments)
ttgen_test(test_generated)
ttgen_test(test_fast_math)  # the headers' sin_cos under -ffast-math
target_compile_options(test_fast_math PRIVATE -ffast-math)
ttgen_test(test_estimator)  # the sensor models and the state estimator
ttgen_test(test_payload)  # experiments/payload.hpp against the derivation (tests/models/payload.yaml)

# Command-line contract: bad input fails clearly and writes nothing; generated/ is current.
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME deep_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deep_tree_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME eval_states COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_states_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outputs_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME interrupt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME run_time_models COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_time_models_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME model_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model_files_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
add_test(NAME generated_is_current COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_is_current.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
# Every table of measured figures in README.md and docs/ is what scripts/tables computes now.
add_test(NAME tables_are_current COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/tables --check --ttgen $<TARGET_FILE:ttgen>)
set_tests_properties(bad_input cli_contract model_files generated_is_current tables_are_current PROPERTIES TIMEOUT 900)

# The generated code as firmware compiles it: float, no exceptions, no RTTI, no double promotion.
add_executable(firmware_float firmware_float.cpp)
target_link_libraries(firmware_float PRIVATE ttgen_runtime)
target_include_directories(firmware_float PRIVATE ${CMAKE_SOURCE_DIR}/firmware)  # flight_controller.hpp
target_compile_options(firmware_float PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Wdouble-promotion -Wfloat-conversion -Werror)
add_test(NAME firmware_float COMMAND firmware_float)
ttgen_test(test_thesis_ch4)
ttgen_test(test_attitude)
target_link_libraries(test_attitude PRIVATE ttgen_committed_models mujoco)
ttgen_test(test_flight)
target_link_libraries(test_flight PRIVATE ttgen_committed_models mujoco)
ttgen_test(test_realistic)  # the realistic profile: sensors, estimator, drives, delay
target_link_libraries(test_realistic PRIVATE ttgen_committed_models mujoco)
ttgen_test(test_rotor_failure)  # flying on without a failed arm: allocation, robust allocation, controller
target_link_libraries(test_rotor_failure PRIVATE ttgen_committed_models)
# The fused functions (dynamics, inverse_dynamics, forward_dynamics) of the committed headers, and
# of two other model files' headers, derived at build time (into the build tree): the arms at 45 deg
# (x_twist_tilt) and a hexacopter's six at 60 deg (hexa_twist_tilt), whose repeated subtrees run in
# 4 and 6 lanes.
set(ttgen_other_dir ${CMAKE_CURRENT_BINARY_DIR}/other_models)
set(ttgen_other_headers)
foreach(model x_twist_tilt hexa_twist_tilt)
  set(header ${ttgen_other_dir}/${model}_full_exact_cad.hpp)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ttgen_other_dir}
    COMMAND $<TARGET_FILE:ttgen> derive --model ${CMAKE_SOURCE_DIR}/models/${model}.yaml --variant full --rules exact
            --params cad --out ${ttgen_other_dir}
    DEPENDS ttgen ${CMAKE_SOURCE_DIR}/models/${model}.yaml ${CMAKE_SOURCE_DIR}/templates/dynamics.hpp.mustache
    COMMENT "ttgen derive: ${model} full exact cad"
    VERBATIM)
  list(APPEND ttgen_other_headers ${header})
endforeach()
add_custom_target(ttgen_other_headers DEPENDS ${ttgen_other_headers})
ttgen_test(test_dynamics)
target_link_libraries(test_dynamics PRIVATE ttgen_experiments)
add_dependencies(test_dynamics ttgen_other_headers)
target_include_directories(test_dynamics PRIVATE ${ttgen_other_dir})

# C99 output: ttgen derive --language c at build time (into the build tree; the committed headers
# stay C++), compiled as strict C99 in double, and compared with the committed C++ headers.
set(ttgen_c_dir ${CMAKE_CURRENT_BINARY_DIR}/c_generated)
set(ttgen_c_sources)
foreach(target "twist_tilt;full;exact;cad;" "twist_tilt;quarter;thesis-ch3;ideal;--runtime-params"
               "double_pendulum;two_links;exact;offset;")
  list(GET target 0 model)
  list(GET target 1 variant)
  list(GET target 2 rules)
  list(GET target 3 params)
  list(GET target 4 extra)
  string(REPLACE "-" "_" rules_id ${rules})
  set(name ${model}_${variant}_${rules_id}_${params})
  if(extra)
    set(name ${name}_runtime)
  endif()
  add_custom_command(
    OUTPUT ${ttgen_c_dir}/${name}.h ${ttgen_c_dir}/${name}.c
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ttgen_c_dir}
    COMMAND $<TARGET_FILE:ttgen> derive --model ${CMAKE_SOURCE_DIR}/models/${model}.yaml --variant ${variant}
            --rules ${rules} --params ${params} ${extra} --language c --out ${ttgen_c_dir}
    DEPENDS ttgen ${CMAKE_SOURCE_DIR}/models/${model}.yaml ${CMAKE_SOURCE_DIR}/templates/dynamics.h.mustache
            ${CMAKE_SOURCE_DIR}/templates/dynamics.c.mustache
    COMMENT "ttgen derive --language c: ${name}"
    VERBATIM)
  list(APPEND ttgen_c_sources ${ttgen_c_dir}/${name}.c)
endforeach()
add_library(ttgen_c_double STATIC ${ttgen_c_sources})
set_target_properties(ttgen_c_double PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(ttgen_c_double PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_include_directories(ttgen_c_double PUBLIC ${ttgen_c_dir})
ttgen_test(test_c_output)
target_link_libraries(test_c_output PRIVATE ttgen_c_double)
add_test(NAME c_output COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/c_output_test.sh $<TARGET_FILE:ttgen> ${CMAKE_SOURCE_DIR})
set_tests_properties(c_output PROPERTIES TIMEOUT 900)

# The CMake package: install into a staging prefix, build tests/cmake_consumer against it.
add_test(NAME cmake_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake_package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(cmake_package PROPERTIES TIMEOUT 600)

# The shell tests' cache (the test binaries' is set above).
get_property(ttgen_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${ttgen_tests} PROPERTIES ENVIRONMENT "${ttgen_test_environment}")
set_tests_properties(run_time_models PROPERTIES ENVIRONMENT "SUITE_CACHE=${CMAKE_BINARY_DIR}/test-cache" TIMEOUT 600)
