# hocap_views: Qt6 widgets and models, each showing part of a Session. They observe core
# objects and never own data.
add_library(hocap_views STATIC
  camera_grid.cpp
  camera_tile.cpp
  frame_prefetcher.cpp
  labelling_view.cpp
  pipeline_panel.cpp
  quality_report_view.cpp
  sync_offset_plot.cpp
  problem_guard.cpp
  problem_table_model.cpp
  scene_pick.cpp
  scene_view.cpp
  timeline.cpp
  vtk_widget.cpp
)
target_include_directories(hocap_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hocap_views PUBLIC hocap_core Qt6::Core Qt6::Gui Qt6::Widgets PRIVATE hocap_warnings)
set_target_properties(hocap_views PROPERTIES AUTOMOC ON)
# The 3D viewport (scene_view.cpp) hosts VTK in a QOpenGLWidget; autoinit registers VTK's
# OpenGL factories. Textures load with OpenCV.
target_link_libraries(hocap_views PUBLIC Qt6::OpenGLWidgets PRIVATE ${VTK_LIBRARIES} opencv_imgcodecs)
vtk_module_autoinit(TARGETS hocap_views MODULES ${VTK_LIBRARIES})
# The object chooser and the add-object dialog (its SDF bake runs on QtConcurrent).
target_sources(hocap_views PRIVATE object_picker.cpp object_list_model.cpp add_object_dialog.cpp)
target_link_libraries(hocap_views PUBLIC Qt6::Concurrent)
