# Camera model, YUV look-up-table segmentation, blobs, collar geometry,
# obstacle/collision and corrupt-frame detectors, and the perception agents
# (DESIGN.md, "Vision").
omniform_library(vision HOT
  SOURCES
    image_view.cc
    yuv_lut_segmenter.cc
    run_length_blob_extractor.cc
    catadioptric_camera.cc
    collar_footprint_model.cc
    teammate_detector.cc
    frame_decoder.cc
    corrupt_frame_detector.cc
    frozen_frame_detector.cc
    obstacle_detector.cc
    obstacle_memory.cc
    frame_perception.cc
    color_blob_extractor.cc
    edge_obstacle_detector.cc
    color_calibration.cc
    color_config_editor.cc
  DEPS omniform::config omniform::agents omniform::messages omniform::estimators Eigen3::Eigen ${OpenCV_LIBS})
