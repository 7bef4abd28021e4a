# UDP endpoint over plain POSIX sockets (no epoll, no Asio): what the real-time link thread may call.
add_library(cellguard_udp STATIC udp_socket.cpp)
target_include_directories(cellguard_udp PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_features(cellguard_udp PUBLIC cxx_std_20)
target_link_libraries(cellguard_udp PRIVATE cellguard_flags)
