include(GoogleTest)

# One executable per module; ctest sees every test case.
#   morphotex_test(NAME [LOCK RESOURCE] SOURCES...): LOCK keeps ctest -j from
#   running two of the tests that take RESOURCE at once.
function(morphotex_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LOCK" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE morphotex::core morphotex::io morphotex::gtest)
  set(lock)
  if(arg_LOCK)
    set(lock RESOURCE_LOCK ${arg_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MORPHOTEX_BIN=$<TARGET_FILE:morphotex>" ${lock})
endfunction()

# Every test that starts `xvfb-run -a` takes this lock: two started at once
# can pick the same free display number, and then one's server fails.
set(xvfb_lock xvfb)

morphotex_test(core_tests
  core/cameras_test.cpp
  core/draw_arrays_test.cpp
  core/few_pairs_test.cpp
  core/fill_test.cpp
  core/labelling_test.cpp
  core/levelling_test.cpp
  core/deformation_test.cpp
  core/heat_geodesics_test.cpp
  core/mesh_test.cpp
  core/quality_test.cpp
  core/solver_test.cpp
  core/solver_edit_test.cpp
  core/several_photos_test.cpp
  core/silhouette_test.cpp
  core/slivers_test.cpp
  core/symmetry_test.cpp
)
# The heat method against exact geodesics: CGAL (header-only, libcgal-dev) as a test-only oracle.
morphotex_test(geodesic_tests core/intrinsic_triangulation_test.cpp core/geodesic_accuracy_test.cpp)
target_link_libraries(geodesic_tests PRIVATE morphotex::cgal_oracle)

morphotex_test(io_tests
  io/scene_test.cpp
  io/result_writer_test.cpp
  io/atomic_output_test.cpp
  io/texture_atlas_test.cpp
)
target_link_libraries(io_tests PRIVATE morphotex::stb) # RGB test photos
morphotex_test(cli_tests
  cli/solve_command_test.cpp
  cli/hardening_test.cpp
  cli/param_table_test.cpp
)
add_dependencies(cli_tests morphotex)
# result.glb against the Khronos glTF validator (npm's gltf-validator, which
# scripts/test.sh installs into build/gltf-validator); skipped without it.
add_test(NAME GltfValidator.ResultGlbPasses COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf/gltf_validator_test.sh $<TARGET_FILE:morphotex>)
set_tests_properties(GltfValidator.ResultGlbPasses PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT "GLTF_VALIDATOR=${PROJECT_BINARY_DIR}/gltf-validator")

# The demo scenes on the fetched assets (examples/).
morphotex_test(demo_tests demos/demo_scenes_test.cpp)
target_compile_definitions(demo_tests PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MORPHOTEX_LANDMARKS_BIN="$<TARGET_FILE:morphotex_landmarks>")
add_dependencies(demo_tests morphotex morphotex_landmarks)
morphotex_test(real_geodesic_tests demos/real_geodesics_test.cpp)
target_link_libraries(real_geodesic_tests PRIVATE morphotex::cgal_oracle)
target_compile_definitions(real_geodesic_tests PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(MORPHOTEX_BUILD_VIEWER)
  morphotex_test(app_tests
    app/camera_controller_test.cpp
    app/background_writer_test.cpp
    app/feature_editor_test.cpp
    app/file_browser_test.cpp
    app/new_scene_test.cpp
    app/progress_test.cpp
    app/scene_model_test.cpp
    app/solver_worker_test.cpp
  )
  target_link_libraries(app_tests PRIVATE morphotex_app_model) # no GL: the model alone
  morphotex_test(viewer_tests LOCK ${xvfb_lock} app/viewer_capture_test.cpp demos/demo_viewer_test.cpp)
  # A file manager's drop, for the viewer's drop test (xdotool cannot drag files).
  find_package(X11 REQUIRED)
  add_executable(xdnd_drop app/xdnd_drop.cpp)
  target_link_libraries(xdnd_drop PRIVATE X11::X11)
  add_dependencies(viewer_tests xdnd_drop)
  # In-process OpenGL: one ctest entry run under its own X server.
  add_executable(render_tests render/gl_program_test.cpp)
  target_include_directories(render_tests PRIVATE ${PROJECT_BINARY_DIR}/src/render/generated)
  target_link_libraries(render_tests PRIVATE morphotex::render morphotex::core morphotex::gtest)
  add_test(NAME render_tests COMMAND xvfb-run -a -s "-screen 0 640x480x24" $<TARGET_FILE:render_tests>)
  set_tests_properties(render_tests PROPERTIES RESOURCE_LOCK ${xvfb_lock})
  target_compile_definitions(viewer_tests PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(viewer_tests morphotex)

  # The worker test again under ThreadSanitizer, with the core compiled the same way.
  option(MORPHOTEX_TSAN_TEST "Build the ThreadSanitizer worker test" ON)
  if(MORPHOTEX_TSAN_TEST)
    get_target_property(core_sources morphotex_core SOURCES)
    list(TRANSFORM core_sources PREPEND ${PROJECT_SOURCE_DIR}/src/core/)
    add_executable(worker_tsan_test app/solver_worker_test.cpp ${PROJECT_SOURCE_DIR}/src/app/solver_worker.cpp ${core_sources})
    target_include_directories(worker_tsan_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(worker_tsan_test PRIVATE -fsanitize=thread -O1 -g)
    target_link_options(worker_tsan_test PRIVATE -fsanitize=thread)
    target_link_libraries(worker_tsan_test PRIVATE morphotex::eigen morphotex::cholmod morphotex::cblas morphotex::threads morphotex::gtest ${CMAKE_DL_LIBS})
    add_test(NAME SolverWorker.ThreadSanitizer COMMAND worker_tsan_test)
    set_tests_properties(SolverWorker.ThreadSanitizer PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 second_deadlock_stack=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/app/tsan.supp")
  endif()
endif()
