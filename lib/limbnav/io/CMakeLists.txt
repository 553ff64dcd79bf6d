limbnav_add_library(NAME io
  SRCS yaml_reader.cc csv.cc oem.cc png_io.cc camera_io.cc frames_csv.cc
       measurements_csv.cc calibration.cc image_sets.cc star_frames_csv.cc
  DEPS camera util yaml-cpp OpenCV::core OpenCV::imgcodecs Eigen3::Eigen)
limbnav_add_test(NAME io_test
  SRCS yaml_reader_test.cc csv_test.cc oem_test.cc png_io_test.cc camera_io_test.cc frames_csv_test.cc
       measurements_csv_test.cc calibration_test.cc star_frames_csv_test.cc
  DEPS io)
