# A program of a tubetree user, built against an installed prefix only:
#   cmake -S consumer -B build -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.20)
project(tubetree_consumer LANGUAGES C)
find_package(tubetree 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE tubetree::tubetree)
set_target_properties(consumer PROPERTIES C_STANDARD 11)
