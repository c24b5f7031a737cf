include(GNUInstallDirs)
# The kinoatlas Python package: build/python/kinoatlas/ holds the pure-Python
# package (python/kinoatlas/: __init__.py, the type stubs, py.typed) and the
# extension kinoatlas._core; importable with PYTHONPATH=build/python.
# cmake --install puts the package into the prefix's site-packages
# (KINOATLAS_PYTHON_INSTALL_DIR); pip installs it too (setup.py).
set(kinoatlas_package_dir ${CMAKE_BINARY_DIR}/python/kinoatlas)
pybind11_add_module(kinoatlas_python MODULE
  module.cpp bind_model.cpp bind_trajectory.cpp bind_planning.cpp bind_execution.cpp)
target_link_libraries(kinoatlas_python PRIVATE kinoatlas fmt::fmt)
set_target_properties(kinoatlas_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${kinoatlas_package_dir})
set(kinoatlas_package_files __init__.py _core.pyi py.typed)
foreach(file ${kinoatlas_package_files})
  configure_file(kinoatlas/${file} ${kinoatlas_package_dir}/${file} COPYONLY)
endforeach()

# Debian's site path is /usr/local/lib/python3.X/dist-packages: the part
# after the prefix, so that --prefix P installs to P/lib/python3.X/dist-packages.
string(REGEX MATCH "lib/python[^/]+/(site|dist)-packages$" kinoatlas_python_site "${Python3_SITEARCH}")
if(NOT kinoatlas_python_site)
  set(kinoatlas_python_site ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(KINOATLAS_PYTHON_INSTALL_DIR ${kinoatlas_python_site} CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
install(TARGETS kinoatlas_python LIBRARY DESTINATION ${KINOATLAS_PYTHON_INSTALL_DIR}/kinoatlas)
list(TRANSFORM kinoatlas_package_files PREPEND ${kinoatlas_package_dir}/)
install(FILES ${kinoatlas_package_files} DESTINATION ${KINOATLAS_PYTHON_INSTALL_DIR}/kinoatlas)
