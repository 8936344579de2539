# core/detect: the learned-model seams (segmenter, hand landmarker, pose estimator), their
# built-in methods and the external-worker protocol.
target_sources(hocap_core PRIVATE
  external_worker.cpp
  multi_view_segmenter.cpp
  pose_estimator.cpp
  prompt_segmenter.cpp
  worker_protocol.cpp
)
# The prompt segmenter's propagation uses OpenCV's optical flow.
target_link_libraries(hocap_core PRIVATE opencv_video)
# The MediaPipe hand pipeline from npm @mediapipe/hands' TFLite files, run through OpenCV dnn.
target_sources(hocap_core PRIVATE
  tflite_model.cpp
  tflite_net_builder.cpp
  palm_detector.cpp
  hand_landmark_model.cpp
  hand_landmarker.cpp
)
target_link_libraries(hocap_core PRIVATE opencv_dnn)
