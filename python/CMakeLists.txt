# The Python module `ilp` (pybind11 from Debian: pybind11-dev, python3-pybind11). The package is
# assembled in ${PROJECT_BINARY_DIR}/python/ilp, so `PYTHONPATH=<build>/python python3 -c "import ilp"`
# works from the build tree, and installed into ${ILP_INSTALL_PYTHONDIR} under the prefix.
pybind11_add_module(ilp_python MODULE NO_EXTRAS  # no LTO: it links serially and says so on every build
  src/module.cpp src/scene_binding.cpp src/goal_binding.cpp src/estimators_binding.cpp
  src/run_cancellable.cpp src/solve_binding.cpp src/result_binding.cpp src/session_binding.cpp)
set(ILP_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/ilp")
set_target_properties(ilp_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${ILP_PYTHON_PACKAGE_DIR}")
# Binding code optimised for size (pybind11's own opt_size target; NO_EXTRAS leaves it out): the
# work is in libilp, the module only converts arguments and results, and -Os compiles its
# template-heavy TU in two thirds of -O3's CPU time (14.0 against 20.6 s, GCC 12).
target_link_libraries(ilp_python PRIVATE ilp::ilp pybind11::opt_size)
target_include_directories(ilp_python PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
ilp_set_warnings(ilp_python)

# The pure-Python files, copied beside the extension (re-copied when they change).
set(ILP_PYTHON_FILES __init__.py __init__.pyi _core.pyi py.typed)
foreach(f ${ILP_PYTHON_FILES})
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/ilp/${f}" "${ILP_PYTHON_PACKAGE_DIR}/${f}" COPYONLY)
endforeach()

# site-packages under the prefix, e.g. lib/python3.11/site-packages (PYTHONPATH=<prefix>/that).
set(ILP_INSTALL_PYTHONDIR "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
  CACHE STRING "where the ilp Python package is installed, relative to the prefix")
if(IS_ABSOLUTE "${ILP_INSTALL_PYTHONDIR}")
  set(ILP_PYTHON_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
else()
  file(RELATIVE_PATH ILP_PYTHON_UP "/ilp-root/${ILP_INSTALL_PYTHONDIR}/ilp" "/ilp-root/${CMAKE_INSTALL_LIBDIR}")
  set(ILP_PYTHON_RPATH "$ORIGIN/${ILP_PYTHON_UP}")
endif()
set_target_properties(ilp_python PROPERTIES INSTALL_RPATH "${ILP_PYTHON_RPATH}")
install(TARGETS ilp_python LIBRARY DESTINATION "${ILP_INSTALL_PYTHONDIR}/ilp")
foreach(f ${ILP_PYTHON_FILES})
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/ilp/${f}" DESTINATION "${ILP_INSTALL_PYTHONDIR}/ilp")
endforeach()
