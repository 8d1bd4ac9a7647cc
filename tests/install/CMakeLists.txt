# The installed prefix (owner: install): cmake --install into the build tree,
# a separate C project against it (find_package, pkg-config), and the Python
# package run with Debian's python3 + python3-numpy.
set(TT_PREFIX ${PROJECT_BINARY_DIR}/install-test/prefix)
set(TT_WORK ${PROJECT_BINARY_DIR}/install-test)
set(here ${CMAKE_CURRENT_SOURCE_DIR})
include(GNUInstallDirs)
add_test(NAME install_prefix COMMAND bash ${here}/install_prefix.sh ${PROJECT_BINARY_DIR}
         ${TT_PREFIX} ${PROJECT_BINARY_DIR}/modules/libtubetree.map ${CMAKE_INSTALL_FULL_DOCDIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(install_prefix PROPERTIES FIXTURES_SETUP tt_prefix TIMEOUT 300)
add_test(NAME install_find_package COMMAND bash ${here}/consumer.sh cmake ${here}/consumer
         ${TT_PREFIX} ${TT_WORK}/consumer-cmake)
add_test(NAME install_pkg_config COMMAND bash ${here}/consumer.sh pkg-config ${here}/consumer
         ${TT_PREFIX} ${TT_WORK}/consumer-pc)
add_test(NAME install_find_package_vtkfilter COMMAND bash ${here}/consumer.sh vtk
         ${here}/consumer_vtk ${TT_PREFIX} ${TT_WORK}/consumer-vtk)
set_tests_properties(install_find_package install_pkg_config install_find_package_vtkfilter PROPERTIES
                     FIXTURES_REQUIRED tt_prefix TIMEOUT 300)
# Debian's python3 (python3-numpy is installed for it), not one earlier on PATH.
find_program(TT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(TT_PYTHON3 python3)
foreach(t surface_y_tree_closed errors extract_phantom run_report)
  add_test(NAME python_${t} COMMAND ${TT_PYTHON3} ${here}/test_python.py ${t} ${TT_WORK}/py-${t})
  set_tests_properties(python_${t} PROPERTIES FIXTURES_REQUIRED tt_prefix TIMEOUT 600
    SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=${TT_PREFIX}/lib/python3/dist-packages;TT_PREFIX=${TT_PREFIX};PYTHONDONTWRITEBYTECODE=1")
endforeach()
