add_subdirectory(rheology)
add_subdirectory(app)
