# Google Benchmark targets (tests/bench/*_benchmark.cc). Not part of CTest: run them by hand (docs/benchmarks/index.md).
file(GLOB HEVSIZE_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
# server_benchmark.cc, watch_load_benchmark.cc, memory_benchmark.cc ... need the integration-test harness: tests/CMakeLists.txt builds it.
list(REMOVE_ITEM HEVSIZE_BENCHMARKS ${CMAKE_CURRENT_SOURCE_DIR}/server_benchmark.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/watch_load_benchmark.cc ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_benchmark.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/scale_out_benchmark.cc ${CMAKE_CURRENT_SOURCE_DIR}/memory_benchmark.cc)
foreach(src ${HEVSIZE_BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hevsize_engine benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE HEVSIZE_SHARED_DIR="${HEVSIZE_SHARED_DIR}")
endforeach()
# dp_solver_benchmark also times `hevsize-engine evaluate` as a whole process.
target_compile_definitions(dp_solver_benchmark PRIVATE HEVSIZE_ENGINE_BIN="$<TARGET_FILE:hevsize-engine>")
add_dependencies(dp_solver_benchmark hevsize-engine)
# figures_benchmark renders the study figures (hevsize_figures) of a synthetic 100 000-evaluation study.
target_link_libraries(figures_benchmark PRIVATE hevsize_figures)
