# core/review: what the review window shows, as plain data built off the UI thread.
target_sources(hocap_core PRIVATE
  quality_tracks.cpp
  review_data.cpp
  scene_builder.cpp
  view_frame.cpp
)
