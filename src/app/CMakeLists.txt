add_library(morphotex_app
  background_writer.cpp
  camera_controller.cpp
  demo_scenes.cpp
  feature_editor.cpp
  file_browser.cpp
  new_scene.cpp
  picking.cpp
  progress.cpp
  scene_model.cpp
  solver_worker.cpp
  viewer.cpp
  viewer_dialogs.cpp
  viewer_panels.cpp
  viewer_scene.cpp
  viewer_view.cpp
)
target_include_directories(morphotex_app PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(morphotex_app
  PUBLIC morphotex::core morphotex::io morphotex::threads
  PRIVATE morphotex::render morphotex::imgui morphotex::gl morphotex::stb)
# `morphotex` without arguments opens examples/elephant.json from the source tree.
target_compile_definitions(morphotex_app PRIVATE MORPHOTEX_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
