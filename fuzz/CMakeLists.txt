# libFuzzer targets, one per input format: each is `NAME_fuzzer`, fed from its seed corpus in
# corpus/NAME/ (`make fuzz` runs each for FUZZ_SECONDS). The library itself is compiled with
# -fsanitize=fuzzer-no-link (top-level CMakeLists.txt), so its branches guide the fuzzer.
file(GLOB bihrt_fuzz_sources CONFIGURE_DEPENDS *_fuzzer.cpp)
foreach(source IN LISTS bihrt_fuzz_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE bihrt bihrt_warnings bihrt_machine)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
