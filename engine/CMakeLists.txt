# The engine: pure C++ (Eigen, NLopt). It includes no gRPC, protobuf or SQLite
# header; tests/CMakeLists.txt checks that.
file(GLOB HEVSIZE_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cycle/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/powertrain/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/dp/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/design/*.cc)
add_library(hevsize_engine STATIC ${HEVSIZE_ENGINE_SOURCES})
target_link_libraries(hevsize_engine PUBLIC Eigen3::Eigen Threads::Threads)
if(TARGET NLopt::nlopt_cxx)
  target_link_libraries(hevsize_engine PUBLIC NLopt::nlopt_cxx)
elseif(TARGET NLopt::nlopt)
  target_link_libraries(hevsize_engine PUBLIC NLopt::nlopt)
endif()

# Renderings of engine results (tables, CSV, JSON): pure C++ over the engine,
# used by hevsize-engine (tools/), the client and the server.
file(GLOB HEVSIZE_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cc)
add_library(hevsize_report STATIC ${HEVSIZE_REPORT_SOURCES})
target_link_libraries(hevsize_report PUBLIC hevsize_engine)

