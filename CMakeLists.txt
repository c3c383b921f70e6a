cmake_minimum_required(VERSION 3.20)
project(morphotex VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MORPHOTEX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MORPHOTEX_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(MORPHOTEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow included)" OFF)
option(MORPHOTEX_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (clang)" OFF)

# Each dependency is found once, from Debian's packages, in third_party/.
add_subdirectory(third_party)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(MORPHOTEX_SANITIZE OR MORPHOTEX_BUILD_FUZZERS)
  # Every finding stops the run: a sanitizer report is a failed test.
  set(sanitizers -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  if(MORPHOTEX_BUILD_FUZZERS)
    list(APPEND sanitizers -fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${sanitizers})
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

add_subdirectory(src)
# Authoring aids for the demo scenes in examples/.
add_subdirectory(tools)

if(MORPHOTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MORPHOTEX_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(MORPHOTEX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
