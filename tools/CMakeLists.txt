# Turns named landmark pairs into the demo scenes' features (examples/README.md).
add_executable(morphotex_landmarks landmarks.cpp)
target_link_libraries(morphotex_landmarks PRIVATE morphotex::core morphotex::io)
