# core/sdf: signed distance fields of object meshes, baked once and cached, for the tracker.
target_sources(hocap_core PRIVATE
  mesh_distance.cpp
  sdf_bake.cpp
  sdf_cache.cpp
  sdf_grid.cpp
)
