# openpty() lives in libutil on older glibc; linking it is harmless on newer ones.
amr_add_test(test_io
  SOURCES
    test_backoff.cpp
    test_can_spec.cpp
    test_can_transport.cpp
    test_candump.cpp
    test_serial_port.cpp
  DEPS amr::amr_io util Threads::Threads
)
