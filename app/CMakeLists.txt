add_subdirectory(hocap)
