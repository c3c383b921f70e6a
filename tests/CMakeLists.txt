include(GoogleTest)

# One executable per module; ctest sees every test case.
function(morphotex_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE morphotex::core morphotex::io morphotex::gtest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MORPHOTEX_BIN=$<TARGET_FILE:morphotex>")
endfunction()

morphotex_test(core_tests
  core/cameras_test.cpp
  core/heat_geodesics_test.cpp
  core/mesh_test.cpp
  core/solver_test.cpp
)
morphotex_test(io_tests
  io/scene_test.cpp
  io/result_writer_test.cpp
)
morphotex_test(cli_tests
  cli/solve_command_test.cpp
)
add_dependencies(cli_tests morphotex)
