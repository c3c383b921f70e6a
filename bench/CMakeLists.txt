# Accuracy table on the synthetic ground truth (docs/accuracy.md).
add_executable(morphotex_evaluate evaluate_synthetic.cpp)
target_link_libraries(morphotex_evaluate PRIVATE morphotex::core)

# Texture-only accuracy against a brute-force reference with exact geodesics (docs/accuracy.md).
add_executable(morphotex_texture_accuracy texture_accuracy.cpp)
target_link_libraries(morphotex_texture_accuracy PRIVATE morphotex::core morphotex::io morphotex::cgal_oracle)
target_compile_definitions(morphotex_texture_accuracy PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The deformation modes against ground truth (docs/accuracy.md).
add_executable(morphotex_deformation_accuracy deformation_accuracy.cpp)
target_link_libraries(morphotex_deformation_accuracy PRIVATE morphotex::core morphotex::io)
target_compile_definitions(morphotex_deformation_accuracy PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Speed (docs/benchmarks.md): Google Benchmark on CGAL's lion and its subdivisions.
add_executable(morphotex_bench solver_bench.cpp)
target_link_libraries(morphotex_bench PRIVATE morphotex::core morphotex::io morphotex::benchmark)
target_compile_definitions(morphotex_bench PRIVATE MORPHOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A lion scene for the viewer's frame-time measurement (scripts/bench-viewer.sh).
add_executable(morphotex_make_lion_scene make_lion_scene.cpp)
target_link_libraries(morphotex_make_lion_scene PRIVATE morphotex::core morphotex::io)
