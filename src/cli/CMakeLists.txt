add_library(morphotex_commands commands.cpp flag_values.cpp)
target_include_directories(morphotex_commands PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(morphotex_commands PUBLIC morphotex::io morphotex::core morphotex::cli11)

add_executable(morphotex main.cpp)
target_link_libraries(morphotex PRIVATE morphotex_commands morphotex::cli11)
target_compile_definitions(morphotex PRIVATE MORPHOTEX_VERSION="${PROJECT_VERSION}")
if(TARGET morphotex_app)
  target_sources(morphotex PRIVATE view_command.cpp) # the viewer's flags
  target_link_libraries(morphotex PRIVATE morphotex_app)
  target_compile_definitions(morphotex PRIVATE MORPHOTEX_HAS_VIEWER=1)
endif()
