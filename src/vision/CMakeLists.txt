# Camera model, YUV look-up-table segmentation, blobs, collar geometry (DESIGN.md, "Vision").
omniform_library(vision
  SOURCES
    image_view.cc
    yuv_lut_segmenter.cc
    run_length_blob_extractor.cc
    catadioptric_camera.cc
    collar_footprint_model.cc
    teammate_detector.cc
  DEPS omniform::config Eigen3::Eigen ${OpenCV_LIBS})
