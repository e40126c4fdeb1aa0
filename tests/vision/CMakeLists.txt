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
  # The carried box of §VI-B.4 (paper_box.yaml) masked by its grasp region.
  omniform_test(carried_object_test SOURCES carried_object_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(obstacle_memory_test SOURCES obstacle_memory_test.cc
    DEPS omniform::vision omniform::sim omniform::estimators ${OpenCV_LIBS})
  omniform_test(corrupt_frame_detector_test SOURCES corrupt_frame_detector_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(frozen_frame_detector_test SOURCES frozen_frame_detector_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(rendered_teammates_test SOURCES rendered_teammates_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  # Two-band collars (collar_bands): identities beyond the palette's 8 colours.
  omniform_test(two_band_collars_test SOURCES two_band_collars_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(perception_agents_test SOURCES perception_agents_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS}
    LABELS threaded)
  # JPEG frames (what udpm:// and a real camera deliver): the paper scenario's config is read.
  omniform_test(jpeg_frames_test SOURCES jpeg_frames_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  target_compile_definitions(jpeg_frames_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  omniform_test(shared_perception_test SOURCES shared_perception_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS}
    LABELS threaded)
endif()

# formation_calibrate_colors' cores: learning a box, writing it into a config.
if(TARGET omniform_sim)
  omniform_test(color_calibration_test SOURCES color_calibration_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
  omniform_test(floor_config_test SOURCES floor_config_test.cc
    DEPS omniform::vision omniform::sim ${OpenCV_LIBS})
endif()
omniform_test(color_config_editor_test SOURCES color_config_editor_test.cc DEPS omniform::vision omniform::config)
target_compile_definitions(color_config_editor_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The tool end to end (the built binary, as tests/tools do).
if(TARGET formation_calibrate_colors AND TARGET omniform_sim)
  omniform_test(calibrate_colors_tool_test SOURCES calibrate_colors_tool_test.cc
    DEPS omniform::vision omniform::sim omniform::config ${OpenCV_LIBS})
  target_compile_definitions(calibrate_colors_tool_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(calibrate_colors_tool_test formation_calibrate_colors)
endif()
