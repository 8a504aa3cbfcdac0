amr_add_test(test_camera_io
  SOURCES
    test_camera_info.cpp
    test_decimation.cpp
    test_file_depth_source.cpp
    test_iio_buffered.cpp
    test_iio_imu.cpp
    test_v4l2_depth_source.cpp
    test_v4l2_fake_driver.cpp
  DEPS amr::amr_camera_io amr::amr_files
)
