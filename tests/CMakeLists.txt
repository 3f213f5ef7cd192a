add_subdirectory(rheology)
add_subdirectory(dem)
add_subdirectory(fem)
add_subdirectory(app)
