# Tests of core/eval.
hocap_add_qtest(test_plot SOURCES test_plot.cpp LIBS opencv_imgproc opencv_imgcodecs)
hocap_add_qtest(test_eval_metrics SOURCES test_eval_metrics.cpp)
hocap_add_qtest(test_calibration_check SOURCES test_calibration_check.cpp)
hocap_add_qtest(test_label_store SOURCES test_label_store.cpp FIXTURES annotated synth)
hocap_add_qtest(test_labelling_session SOURCES test_labelling_session.cpp FIXTURES annotated)
