# The viewer's model: the scene, its edits, the solver worker, the camera and
# picking, file browsing. No window, no GL, no ImGui: tests/app drive it alone.
add_library(morphotex_app_model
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
)
target_include_directories(morphotex_app_model PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(morphotex_app_model PUBLIC morphotex::core morphotex::io morphotex::threads morphotex::glm)
# `morphotex` without arguments opens examples/elephant.json from the source tree.
target_compile_definitions(morphotex_app_model PRIVATE MORPHOTEX_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# The window over the model: GLFW, the renderer and the ImGui panels.
add_library(morphotex_app
  display_panel.cpp
  features_panel.cpp
  file_dialog.cpp
  photo_panel.cpp
  solver_panel.cpp
  viewer.cpp
  viewer_dialogs.cpp
  viewer_panels.cpp
  viewer_scene.cpp
  viewer_view.cpp
)
target_link_libraries(morphotex_app
  PUBLIC morphotex_app_model
  PRIVATE morphotex::render morphotex::imgui morphotex::gl morphotex::stb)
