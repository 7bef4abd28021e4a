cellguard_add_test(controller_test
  SOURCES
    damped_pseudoinverse_test.cpp
    evasion_test.cpp
    presence_limit_test.cpp
    recovery_wait_test.cpp
    prioritized_clik_test.cpp
    reference_limiter_test.cpp
    safety_behaviour_test.cpp
    safety_controller_test.cpp
    task_release_test.cpp
  LIBS cellguard_config)

# Its own binary: it replaces the global allocation functions, and compiles the controller's Eigen code with
# EIGEN_RUNTIME_NO_MALLOC (with assertions on, so that Eigen's check can fire).
cellguard_add_test(controller_no_allocation_test
  SOURCES
    no_allocation_test.cpp
    ${CMAKE_SOURCE_DIR}/control/damped_pseudoinverse.cpp
    ${CMAKE_SOURCE_DIR}/control/prioritized_clik.cpp
    ${CMAKE_SOURCE_DIR}/control/presence_limit.cpp
  LIBS cellguard_config cellguard_test_allocation_counter)
target_compile_definitions(controller_no_allocation_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(controller_no_allocation_test PRIVATE -UNDEBUG)

# The derivation of config/thresholds/derived.yaml (docs/controller.md); prints the tables of the document.
cellguard_add_test(threshold_derivation_test
  SOURCES threshold_derivation_test.cpp
  LIBS cellguard_config)
