# core/export: the final annotation written out for other tools (HO-Cap, BOP, COCO, YOLO, video).
# One format per file pair; overlay.cpp draws a label over its image (video, report thumbnails).
target_sources(hocap_core PRIVATE
  bop.cpp
  coco.cpp
  coco_rle.cpp
  export_files.cpp
  export_input.cpp
  hocap_export.cpp
  mask_stats.cpp
  overlay.cpp
  video.cpp
  yolo.cpp
)
# The video export's cv::VideoWriter (FFmpeg/GStreamer backends; no GUI toolkit, no Qt).
target_link_libraries(hocap_core PRIVATE opencv_videoio)
