include(GoogleTest)
add_subdirectory(render)
