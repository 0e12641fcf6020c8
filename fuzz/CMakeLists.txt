# libFuzzer targets for the readers of user input (torch-free). Built only with
# -DBOMS_FUZZ=ON and clang; `make fuzz` builds and runs each for a bounded time.
foreach(t journal manifest config distances)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE boms_session boms_manifest boms_select boms_core)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
