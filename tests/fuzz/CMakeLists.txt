# libFuzzer harnesses (clang only): scripts/fuzz.sh builds and runs them.
# Each links the core and io libraries built with the same instrumentation.
function(morphotex_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE morphotex::io morphotex::core)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()

foreach(format off obj ply stl)
  morphotex_fuzzer(fuzz_${format} fuzz_mesh.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE MORPHOTEX_FUZZ_FORMAT="${format}")
endforeach()
morphotex_fuzzer(fuzz_photo fuzz_photo.cpp)
morphotex_fuzzer(fuzz_scene fuzz_scene.cpp)
