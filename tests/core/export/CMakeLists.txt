# Tests of core/export.
hocap_add_qtest(test_coco_rle SOURCES test_coco_rle.cpp)
hocap_add_qtest(test_overlay SOURCES test_overlay.cpp LIBS opencv_imgproc)
