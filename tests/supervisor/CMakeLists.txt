cellguard_add_test(supervisor_status_test
  SOURCES status_test.cpp
  LIBS cellguard_supervisor)
cellguard_add_test(supervisor_control_socket_test
  SOURCES control_socket_test.cpp
  LIBS cellguard_supervisor Threads::Threads)
cellguard_add_test(supervisor_reload_test
  SOURCES reload_test.cpp
  LIBS cellguard_supervisor)
cellguard_add_test(supervisor_systemd_test
  SOURCES systemd_notify_test.cpp
  LIBS cellguard_supervisor)
cellguard_add_test(supervisor_signal_test
  SOURCES signal_test.cpp
  LIBS cellguard_supervisor Threads::Threads)
cellguard_add_test(supervisor_cli_test
  SOURCES cli_control_test.cpp
  LIBS cellguard_supervisor Threads::Threads)
add_dependencies(supervisor_cli_test cellguard)
