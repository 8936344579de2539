# core/hands: the MANO model (the user's files, the stand-in), kinematics, fitting.
target_sources(hocap_core PRIVATE)
