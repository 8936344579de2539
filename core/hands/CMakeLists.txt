# core/hands: the MANO model (the user's files, the stand-in), kinematics, fitting.
target_sources(hocap_core PRIVATE
  # The pickle reader lives in core/io but is only needed for MANO's model files.
  ${CMAKE_CURRENT_SOURCE_DIR}/../io/pickle.cpp
  mano_files.cpp
  mano_model.cpp
  keypoint_triangulator.cpp
  trajectory.cpp
  mano_joints.cpp
  mano_surface.cpp
  mano_fitter.cpp
  mano_shape.cpp
  pose_window.cpp
)
