# ABB EGM controller link (daemon side): the project's proto2 schema, the codec, the session state machine.
# No sockets.

# Generated code gets its own library without the project's warning flags; its headers are included as
# SYSTEM so that -Werror in cellguard targets never trips on protoc's output.
protobuf_generate_cpp(_egm_proto_sources _egm_proto_headers egm.proto)
add_library(cellguard_egm_proto STATIC ${_egm_proto_sources} ${_egm_proto_headers})
target_include_directories(cellguard_egm_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(cellguard_egm_proto PUBLIC cxx_std_20)
target_link_libraries(cellguard_egm_proto PUBLIC protobuf::libprotobuf)

add_library(cellguard_egm STATIC
  codec.cpp
  framing.cpp
  joint_speed_estimator.cpp
  session.cpp)
target_include_directories(cellguard_egm PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_features(cellguard_egm PUBLIC cxx_std_20)
# The generated header is an implementation detail of codec.cpp: users see only the project's types.
target_link_libraries(cellguard_egm PUBLIC cellguard_orca PRIVATE cellguard_egm_proto cellguard_flags)
