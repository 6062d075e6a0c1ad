# libFuzzer target (scripts/fuzz): the model loader, then the derivation of the smallest variant.
# Built only with -DTTGEN_FUZZ=ON and clang (the top CMakeLists adds the sanitizers and coverage).
add_executable(fuzz_model fuzz_model.cpp)
target_link_libraries(fuzz_model PRIVATE ttgen_derive)
target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer)
