# Tests of core/export.
hocap_add_qtest(test_coco_rle SOURCES test_coco_rle.cpp)
hocap_add_qtest(test_overlay SOURCES test_overlay.cpp LIBS opencv_imgproc)
hocap_add_qtest(test_bop_scene SOURCES test_bop_scene.cpp)
