omniform_test(vision_test
  SOURCES
    yuv_lut_segmenter_test.cc
    run_length_blob_extractor_test.cc
    catadioptric_camera_test.cc
    teammate_detector_test.cc
  DEPS omniform::vision ${OpenCV_LIBS} GTest::gmock)

# On frames the simulator's renderer draws (the renderer is the truth; the
# vision library itself does not depend on the simulator).
if(TARGET omniform_sim)
  omniform_test(obstacle_detector_test SOURCES obstacle_detector_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(corrupt_frame_detector_test SOURCES corrupt_frame_detector_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(rendered_teammates_test SOURCES rendered_teammates_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(perception_agents_test SOURCES perception_agents_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS}
    LABELS threaded)
endif()
