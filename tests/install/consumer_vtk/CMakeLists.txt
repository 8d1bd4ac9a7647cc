# A VTK program of a tubetree user, built against an installed prefix only:
#   cmake -S consumer_vtk -B build -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.20)
project(tubetree_consumer_vtk LANGUAGES CXX)
find_package(tubetree 0.1 CONFIG REQUIRED COMPONENTS vtkfilter)
find_package(VTK REQUIRED COMPONENTS FiltersSources)
add_executable(consumer_vtk consumer_vtk.cxx)
target_link_libraries(consumer_vtk PRIVATE tubetree::vtkfilter VTK::FiltersSources)
set_target_properties(consumer_vtk PROPERTIES CXX_STANDARD 17)
vtk_module_autoinit(TARGETS consumer_vtk MODULES VTK::FiltersSources)
