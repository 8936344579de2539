# hocap_views: Qt6 widgets and models, each showing part of a Session. They observe core
# objects and never own data.
add_library(hocap_views STATIC
  problem_table_model.cpp
)
target_include_directories(hocap_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hocap_views PUBLIC hocap_core Qt6::Core Qt6::Gui Qt6::Widgets PRIVATE hocap_warnings)
set_target_properties(hocap_views PROPERTIES AUTOMOC ON)
