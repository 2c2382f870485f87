# The Python module: `import cascade` from build/python (PYTHONPATH), or installed by
# `cmake --install` into Debian's dist-packages. Debian's own Python 3 and pybind11.
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(_cascade NO_EXTRAS cascade_module.cc)
target_link_libraries(_cascade PRIVATE cascade_eval cascade_train nlohmann_json::nlohmann_json cascade_warnings)
set(cascade_python_dir ${CMAKE_BINARY_DIR}/python/cascade)
set_target_properties(_cascade PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${cascade_python_dir})
# The pure-Python part of the package, next to the extension in the build tree.
file(GLOB cascade_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cascade/*.py)
foreach(source ${cascade_python_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${cascade_python_dir}/${name} COPYONLY)
endforeach()

# Debian's layout: /usr/lib/python3/dist-packages (under the install prefix).
set(CASCADE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING "Where cmake --install puts the cascade package")
install(TARGETS _cascade LIBRARY DESTINATION ${CASCADE_PYTHON_INSTALL_DIR}/cascade)
install(FILES ${cascade_python_sources} DESTINATION ${CASCADE_PYTHON_INSTALL_DIR}/cascade)
