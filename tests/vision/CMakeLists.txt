omniform_test(vision_test
  SOURCES
    yuv_lut_segmenter_test.cc
    run_length_blob_extractor_test.cc
    catadioptric_camera_test.cc
    teammate_detector_test.cc
  DEPS omniform::vision ${OpenCV_LIBS} GTest::gmock)
