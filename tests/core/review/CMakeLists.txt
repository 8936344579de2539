# Tests of core/review.
hocap_add_qtest(test_quality_tracks SOURCES test_quality_tracks.cpp FIXTURES annotated)
hocap_add_qtest(test_edit_history SOURCES test_edit_history.cpp)
hocap_add_qtest(test_view_frame SOURCES test_view_frame.cpp FIXTURES annotated LIBS opencv_imgcodecs opencv_imgproc)
hocap_add_qtest(test_scene_builder SOURCES test_scene_builder.cpp FIXTURES annotated LIBS opencv_imgcodecs)
hocap_add_qtest(test_studio_session SOURCES test_studio_session.cpp FIXTURES synth LIBS opencv_imgcodecs)
hocap_add_qtest(test_fixes SOURCES test_fixes.cpp)
