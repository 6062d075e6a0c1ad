# A firmware-like project that uses the installed ttgen package: it derives its equations of
# motion from a model file at build time, as C++ and as C, and again when the model changes.
#   cmake -S tests/cmake_consumer -B B -DCMAKE_PREFIX_PATH=<install prefix> -DCONSUMER_MODEL=<model.yaml>
# Run by tests/cmake_package_test.sh.
cmake_minimum_required(VERSION 3.18)
project(ttgen_consumer C CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(ttgen 0.1 REQUIRED)
set(CONSUMER_MODEL "" CACHE FILEPATH "the model file (a copy of models/double_pendulum.yaml)")

add_executable(consumer_cpp main.cpp)
ttgen_add_equations(TARGET consumer_cpp MODEL ${CONSUMER_MODEL} VARIANT two_links RULES exact PARAMS offset)
target_link_libraries(consumer_cpp PRIVATE ttgen::runtime)  # the installed controllers

add_executable(consumer_c main.c)
set_target_properties(consumer_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(consumer_c PRIVATE m)
ttgen_add_equations(TARGET consumer_c MODEL ${CONSUMER_MODEL} VARIANT two_links RULES exact PARAMS offset
                    RUNTIME_PARAMS LANGUAGE c)
