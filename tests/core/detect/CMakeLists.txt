# Tests of core/detect.
hocap_add_qtest(test_external_worker SOURCES test_external_worker.cpp test_worker_scripts.cpp)
# MediaPipe Hands through OpenCV dnn on opencv-doc's real hand photo (models from npm, see
# packaging/setup.sh).
hocap_add_qtest(test_hand_landmarker SOURCES test_hand_landmarker.cpp LIBS opencv_imgcodecs opencv_imgproc)
# The TFLite reader and net builder on corrupted models (a tiny one written by the test, and the
# real landmark model from npm where setup.sh installed it).
hocap_add_qtest(test_tflite_model SOURCES test_tflite_model.cpp LIBS opencv_dnn)
# The built-in prompt segmenter on the synthetic fixture's first frame against its true masks.
hocap_add_qtest(test_prompt_segmenter SOURCES test_prompt_segmenter.cpp FIXTURES synth LIBS opencv_imgcodecs)
