# hevsize_figures: the paper's figures and the study views as SVG,
# used by the server's dashboard and by `hevsize report`. Pure C++ on the
# proto messages and the engine model; links no gRPC service, SQLite or
# server code (tests/check_include_boundaries.cmake).
add_library(hevsize_figures STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/svg.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/contour.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/study_view.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/figures.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/surface_figures.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/design_figures.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/near_optimal_figures.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/report_page.cc)
target_link_libraries(hevsize_figures PUBLIC hevsize_api hevsize_proto hevsize_engine)
