# The simulated IRC5 for the ORCA-style and EGM links: 250 Hz clock, servo model, fault injection (tools only).
if(NOT TARGET cellguard_sim_controller)
  add_library(cellguard_sim_controller STATIC
    ${CMAKE_CURRENT_LIST_DIR}/servo_model.cpp
    ${CMAKE_CURRENT_LIST_DIR}/simulated_controller.cpp
    ${CMAKE_CURRENT_LIST_DIR}/egm_controller.cpp)
  target_include_directories(cellguard_sim_controller PUBLIC ${CMAKE_SOURCE_DIR})
  target_compile_features(cellguard_sim_controller PUBLIC cxx_std_20)
  target_link_libraries(cellguard_sim_controller PUBLIC cellguard_orca cellguard_udp
                                               PRIVATE cellguard_egm_proto cellguard_flags)
endif()
