add_library(morphotex_io
  atomic_output.cpp
  default_scene.cpp
  fill_texture.cpp
  texture_atlas.cpp
  gltf_writer.cpp
  image.cpp
  text_mesh_readers.cpp
  mesh_io.cpp
  read_file.cpp
  preview.cpp
  result_colours.cpp
  result_writer.cpp
  scene.cpp
  subject_mask.cpp
)
target_include_directories(morphotex_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(morphotex_io PUBLIC morphotex::core morphotex::json PRIVATE morphotex::openmesh morphotex::stb morphotex::tinygltf)
add_library(morphotex::io ALIAS morphotex_io)
