# The spot placement optimiser (docs/placement.md): candidate nodes, Monte Carlo samples, the detection
# matrix, the objectives and their solvers (CBC for the integer programs). Used by `cellguard placement`,
# its tests and its benchmark. Safe to include twice.
if(NOT TARGET cellguard_placement)
  pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
  add_library(cellguard_placement STATIC
    ${CMAKE_SOURCE_DIR}/tools/placement/candidate_nodes.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/coverage_ilp.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/detection_matrix.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/placement_setup.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/plan.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/report.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/samples.cpp
    ${CMAKE_SOURCE_DIR}/tools/placement/selection.cpp)
  target_include_directories(cellguard_placement PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_placement PUBLIC cellguard_control cellguard_simcell
                                            PRIVATE cellguard_config PkgConfig::CBC Boost::headers Threads::Threads
                                                    cellguard_flags)
endif()
