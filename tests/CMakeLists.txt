add_subdirectory(rheology)
add_subdirectory(dem)
add_subdirectory(app)
