# A tiny project outside demla that uses an installed demla through find_package (the
# install test builds and runs it against a fresh prefix).
cmake_minimum_required(VERSION 3.25)
project(demla_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(demla 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE demla::la demla::dem demla::compare)
