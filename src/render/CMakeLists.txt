file(GLOB MORPHOTEX_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/generated/render/embedded_shaders.h)
add_custom_command(
  OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders -DOUTPUT=${EMBEDDED}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${MORPHOTEX_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders")

add_library(morphotex_render gl_program.cpp mesh_view.cpp offscreen.cpp ${EMBEDDED})
target_include_directories(morphotex_render PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(morphotex_render PUBLIC morphotex::gl morphotex::eigen)
add_library(morphotex::render ALIAS morphotex_render)
