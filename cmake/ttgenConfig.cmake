# find_package(ttgen): the installed ttgen program as the imported executable ttgen::ttgen, and
#   ttgen_add_equations(TARGET <target> MODEL <file> VARIANT <v> RULES <r> PARAMS <p>
#                       [RUNTIME_PARAMS] [LANGUAGE cpp|c])
# which derives the equations of motion of MODEL when <target> is built, and again whenever MODEL
# (or the ttgen program) changes, into <current binary dir>/ttgen_generated/, adds the generated
# files to <target>'s sources and that directory to its include path. See README.md, "CMake".
include(CMakeFindDependencyMacro)

get_filename_component(_ttgen_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
set(TTGEN_EXECUTABLE "${_ttgen_prefix}/bin/ttgen")
set(TTGEN_TEMPLATE_DIR "${_ttgen_prefix}/share/ttgen/templates")
set(_ttgen_runtime_dir "${_ttgen_prefix}/include/ttgen/runtime")
unset(_ttgen_prefix)
if(NOT EXISTS "${TTGEN_EXECUTABLE}")
  set(ttgen_FOUND FALSE)
  set(ttgen_NOT_FOUND_MESSAGE "ttgen: ${TTGEN_EXECUTABLE} is missing from the installation")
  return()
endif()
if(NOT TARGET ttgen::ttgen)
  add_executable(ttgen::ttgen IMPORTED)
  set_target_properties(ttgen::ttgen PROPERTIES IMPORTED_LOCATION "${TTGEN_EXECUTABLE}")
endif()
# The runtime (controllers over any generated model; header-only, Eigen on the host side): link
# ttgen::runtime and add the equations with ttgen_add_equations.
if(NOT TARGET ttgen::runtime)
  find_dependency(Eigen3)
  add_library(ttgen::runtime INTERFACE IMPORTED)
  set_target_properties(ttgen::runtime PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_ttgen_runtime_dir}"
                                                  INTERFACE_LINK_LIBRARIES Eigen3::Eigen)
endif()
unset(_ttgen_runtime_dir)

function(ttgen_add_equations)
  cmake_parse_arguments(PARSE_ARGV 0 arg "RUNTIME_PARAMS" "TARGET;MODEL;VARIANT;RULES;PARAMS;LANGUAGE" "")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "ttgen_add_equations: unexpected arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  foreach(required TARGET MODEL VARIANT RULES PARAMS)
    if(NOT arg_${required})
      message(FATAL_ERROR "ttgen_add_equations: ${required} is required "
                          "(TARGET t MODEL file VARIANT v RULES r PARAMS p [RUNTIME_PARAMS] [LANGUAGE cpp|c])")
    endif()
  endforeach()
  if(NOT arg_LANGUAGE)
    set(arg_LANGUAGE cpp)
  endif()
  if(NOT arg_LANGUAGE STREQUAL "cpp" AND NOT arg_LANGUAGE STREQUAL "c")
    message(FATAL_ERROR "ttgen_add_equations: LANGUAGE ${arg_LANGUAGE}: expected cpp or c")
  endif()
  if(NOT TARGET ${arg_TARGET})
    message(FATAL_ERROR "ttgen_add_equations: TARGET ${arg_TARGET} is not a target (add_executable or add_library first)")
  endif()
  get_filename_component(model "${arg_MODEL}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  # The generated files' names come from the model (its `name:`): an edited model reconfigures,
  # so a renamed model derives into its new files instead of every build re-running the old rule.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${model}")
  set(out "${CMAKE_CURRENT_BINARY_DIR}/ttgen_generated")
  set(flags --model "${model}" --variant "${arg_VARIANT}" --rules "${arg_RULES}" --params "${arg_PARAMS}"
            --language "${arg_LANGUAGE}" --templates "${TTGEN_TEMPLATE_DIR}")
  if(arg_RUNTIME_PARAMS)
    list(APPEND flags --runtime-params)
  endif()
  # The file names come from the model (its name) and the flags: ttgen says which, and checks
  # the model and the flags now, at configure time, without deriving.
  execute_process(COMMAND "${TTGEN_EXECUTABLE}" derive ${flags} --out "${out}" --dry-run
                  OUTPUT_VARIABLE files ERROR_VARIABLE error RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ttgen_add_equations(${arg_TARGET}): ${error}")
  endif()
  string(REPLACE "\n" ";" files "${files}")
  # Files an earlier configuration generated for this target that this one does not (the model was
  # renamed): removed, so that no stale header is compiled in their place.
  foreach(old IN LISTS TTGEN_GENERATED_${arg_TARGET})
    if(NOT old IN_LIST files)
      file(REMOVE "${old}")
    endif()
  endforeach()
  set(TTGEN_GENERATED_${arg_TARGET} "${files}" CACHE INTERNAL "the files ttgen_add_equations generates for ${arg_TARGET}")
  file(GLOB templates "${TTGEN_TEMPLATE_DIR}/*.mustache")
  add_custom_command(
    OUTPUT ${files}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${out}"
    COMMAND ttgen::ttgen derive ${flags} --out "${out}"
    # derive leaves a file with unchanged bytes untouched; the build still needs the outputs newer
    # than what they were made from, or it would derive again on every build.
    COMMAND "${CMAKE_COMMAND}" -E touch_nocreate ${files}
    DEPENDS "${model}" ttgen::ttgen ${templates}
    COMMENT "ttgen: deriving ${arg_VARIANT}/${arg_RULES}/${arg_PARAMS} (${arg_LANGUAGE}) from ${arg_MODEL}"
    VERBATIM)
  target_sources(${arg_TARGET} PRIVATE ${files})
  get_target_property(type ${arg_TARGET} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${arg_TARGET} INTERFACE "${out}")
  else()
    target_include_directories(${arg_TARGET} PUBLIC "${out}")
  endif()
endfunction()
