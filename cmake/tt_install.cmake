# What `cmake --install build --prefix P` puts under P (owner: install):
#   bin/tubetree                         the command line
#   lib/libtubetree.so.0                 the C API of every floor (SONAME libtubetree.so.0)
#   lib/libtt_vtkfilter.so.0             the VTK / ParaView filter (tubetree::vtkfilter)
#   include/tubetree/*.h                 the public headers (+ vtkTubeTreeSurfaceFilter.h)
#   lib/cmake/tubetree/                  find_package(tubetree CONFIG) -> tubetree::tubetree
#   lib/pkgconfig/tubetree.pc            pkg-config --cflags --libs tubetree
#   share/man/man1/tubetree.1            the manual page
#   lib/python3/dist-packages/tubetree/  the Python package (ctypes over libtubetree.so.0)
#     + tubetree-VERSION.dist-info/      its metadata (name, version, license)
#   share/doc/tubetree/                  README.md, docs/ (docs/LICENSE.md: BSD-3-Clause)
# GNUInstallDirs: lib/ under a private prefix; Debian's multiarch directory
# under /usr (the Python package finds the library either way).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tubetree)
set(TT_PYTHON_DIR lib/python3/dist-packages)

install(TARGETS tubetree RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS tt_shared EXPORT tubetreeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The VTK filter has its own export set: only a host that asks for it needs VTK.
install(TARGETS tt_vtkfilter EXPORT tubetreeVtkTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${TT_PUBLIC_HEADERS} ${PROJECT_SOURCE_DIR}/modules/src/vtkTubeTreeSurfaceFilter.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tubetree)

install(EXPORT tubetreeTargets NAMESPACE tubetree:: DESTINATION ${TT_CMAKE_DIR})
install(EXPORT tubetreeVtkTargets NAMESPACE tubetree:: DESTINATION ${TT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tubetreeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tubetreeConfig.cmake INSTALL_DESTINATION ${TT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tubetreeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tubetreeConfig.cmake
              ${PROJECT_BINARY_DIR}/tubetreeConfigVersion.cmake DESTINATION ${TT_CMAKE_DIR})

# Relocatable: the prefix is found from where the .pc file lies (a prefix
# given to cmake --install need not be the configured one).
file(RELATIVE_PATH TT_PC_TO_PREFIX /P/${CMAKE_INSTALL_LIBDIR}/pkgconfig /P)
configure_file(${PROJECT_SOURCE_DIR}/cmake/tubetree.pc.in ${PROJECT_BINARY_DIR}/tubetree.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tubetree.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(FILES ${PROJECT_SOURCE_DIR}/apps/tubetree.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# The documentation as in the source tree (the README's docs/ links resolve);
# the Slicer module's documentation-url points at this README.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        FILES_MATCHING PATTERN "*.md")

# Python: the package as it is in apps/python, plus _build.py with the
# version and where the library lies relative to the package.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/apps/python/tubetree DESTINATION ${TT_PYTHON_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(CODE "
  get_filename_component(tt_prefix \"\${CMAKE_INSTALL_PREFIX}\" ABSOLUTE)
  file(RELATIVE_PATH rel \"\${tt_prefix}/${TT_PYTHON_DIR}/tubetree\"
       \"\${tt_prefix}/${CMAKE_INSTALL_LIBDIR}\")
  file(WRITE \"\$ENV{DESTDIR}\${tt_prefix}/${TT_PYTHON_DIR}/tubetree/_build.py\"
    \"# written by cmake --install\\nVERSION = '${PROJECT_VERSION}'\\nLIBRARY = 'libtubetree.so.${PROJECT_VERSION_MAJOR}'\\nLIBDIR = '\${rel}'\\n\")
  message(STATUS \"Installing: \${tt_prefix}/${TT_PYTHON_DIR}/tubetree/_build.py\")
  set(meta \"\$ENV{DESTDIR}\${tt_prefix}/${TT_PYTHON_DIR}/tubetree-${PROJECT_VERSION}.dist-info\")
  file(WRITE \"\${meta}/METADATA\" \"Metadata-Version: 2.1\\nName: tubetree\\nVersion: ${PROJECT_VERSION}\\nSummary: CT angiography to vessel centerlines and smooth watertight quad surfaces\\nLicense: BSD-3-Clause\\nClassifier: License :: OSI Approved :: BSD License\\nRequires-Dist: numpy\\n\")
  file(WRITE \"\${meta}/INSTALLER\" \"cmake\\n\")
  message(STATUS \"Installing: \${meta}/METADATA\")
")
