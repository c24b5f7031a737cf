include(GNUInstallDirs)
# The kinoatlas Python module: build/python/kinoatlas*.so, importable with
# PYTHONPATH=build/python; cmake --install puts it into the prefix's
# site-packages (KINOATLAS_PYTHON_INSTALL_DIR).
pybind11_add_module(kinoatlas_python MODULE
  module.cpp bind_model.cpp bind_trajectory.cpp bind_planning.cpp bind_execution.cpp)
target_link_libraries(kinoatlas_python PRIVATE kinoatlas fmt::fmt)
set_target_properties(kinoatlas_python PROPERTIES
  OUTPUT_NAME kinoatlas
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Debian's site path is /usr/local/lib/python3.X/dist-packages: the part
# after the prefix, so that --prefix P installs to P/lib/python3.X/dist-packages.
string(REGEX MATCH "lib/python[^/]+/(site|dist)-packages$" kinoatlas_python_site "${Python3_SITEARCH}")
if(NOT kinoatlas_python_site)
  set(kinoatlas_python_site ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(KINOATLAS_PYTHON_INSTALL_DIR ${kinoatlas_python_site} CACHE STRING
    "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS kinoatlas_python LIBRARY DESTINATION ${KINOATLAS_PYTHON_INSTALL_DIR})
