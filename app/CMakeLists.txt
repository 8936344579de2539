add_subdirectory(hocap)
add_subdirectory(hocap-studio)
