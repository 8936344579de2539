# core/geometry: camera model, SE(3), depth to points, fusion, the CPU rasteriser.
target_sources(hocap_core PRIVATE)
