# core/review: what the review window shows, as plain data built off the UI thread.
target_sources(hocap_core PRIVATE
  edit_history.cpp
  fixes.cpp
  prompt_preview.cpp
  qa_marks.cpp
  quality_tracks.cpp
  review_data.cpp
  scene_builder.cpp
  studio_session.cpp
  view_frame.cpp
)
