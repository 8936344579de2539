# Tests of core/hands.
# The stand-in MANO pickles (MANO itself is licensed, never shipped) come from this script.
set(HOCAP_MANO_FIXTURE_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/make_mano_fixture.py)

# The pickle reader is in core/io but exists for MANO's files, so its test is registered here.
hocap_add_qtest(test_pickle PERF SOURCES ../io/test_pickle.cpp)
hocap_add_qtest(test_mano_model SOURCES test_mano_model.cpp LIBS Ceres::ceres)
hocap_add_qtest(test_mano_files SOURCES test_mano_files.cpp)
foreach(t test_mano_model test_mano_files)
  target_compile_definitions(${t} PRIVATE HOCAP_MANO_FIXTURE_SCRIPT="${HOCAP_MANO_FIXTURE_SCRIPT}")
endforeach()
# Real stereo chessboard pairs from opencv-doc, calibrated with OpenCV inside the test.
hocap_add_qtest(test_triangulation_real SOURCES test_triangulation_real.cpp LIBS opencv_calib3d opencv_imgcodecs opencv_imgproc)
hocap_add_qtest(test_trajectory SOURCES test_trajectory.cpp)
hocap_add_qtest(test_mano_fitter SOURCES test_mano_fitter.cpp)
hocap_add_qtest(test_pose_window SOURCES test_pose_window.cpp)
