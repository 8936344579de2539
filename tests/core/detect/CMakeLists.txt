# Tests of core/detect.
hocap_add_qtest(test_external_worker SOURCES test_external_worker.cpp test_worker_scripts.cpp)
# MediaPipe Hands through OpenCV dnn on opencv-doc's real hand photo (models from npm, see
# packaging/setup.sh).
hocap_add_qtest(test_hand_landmarker SOURCES test_hand_landmarker.cpp LIBS opencv_imgcodecs opencv_imgproc)
