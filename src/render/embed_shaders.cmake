# Turns every file of SHADER_DIR into a raw string in OUTPUT, so that the
# program finds its shaders wherever it runs from.
file(GLOB shaders "${SHADER_DIR}/*.vert" "${SHADER_DIR}/*.frag")
set(content "#pragma once\n// Generated from shaders/ at build time.\n#include <string_view>\nnamespace morphotex::render::shaders {\n")
foreach(shader ${shaders})
  get_filename_component(name ${shader} NAME)
  string(REPLACE "." "_" symbol ${name})
  file(READ ${shader} text)
  string(APPEND content "inline constexpr std::string_view ${symbol} = R\"glsl(${text})glsl\";\n")
endforeach()
string(APPEND content "} // namespace morphotex::render::shaders\n")
file(WRITE "${OUTPUT}.tmp" "${content}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
