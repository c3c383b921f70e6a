add_library(morphotex_core
  cameras.cpp
  contour.cpp
  deformation.cpp
  dense_product.cpp
  distance_cache.cpp
  fill.cpp
  draw_arrays.cpp
  feature_term.cpp
  heat_geodesics.cpp
  intrinsic_triangulation.cpp
  labelling.cpp
  levelling.cpp
  linear_solver.cpp
  mesh.cpp
  nearest_pixel.cpp
  operators.cpp
  outline_term.cpp
  parallel.cpp
  param_table.cpp
  photo_term.cpp
  quality.cpp
  raster.cpp
  shape_frame.cpp
  shapes.cpp
  solver.cpp
  symmetry.cpp
  synthetic_scene.cpp
  visibility.cpp
)
target_include_directories(morphotex_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(morphotex_core PUBLIC morphotex::eigen PRIVATE morphotex::graphcut morphotex::cholmod morphotex::cblas morphotex::threads ${CMAKE_DL_LIBS})
add_library(morphotex::core ALIAS morphotex_core)
