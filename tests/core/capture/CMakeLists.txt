# Tests of core/capture: synchronisation, pose interpolation, image conversion, and whole bag
# imports of bags the tests record with librosbag.
hocap_add_qtest(test_stream_sync SOURCES test_stream_sync.cpp LIBS opencv_imgcodecs opencv_imgproc)
hocap_add_qtest(test_bag_import SOURCES test_bag_import.cpp LIBS opencv_imgcodecs opencv_imgproc)
