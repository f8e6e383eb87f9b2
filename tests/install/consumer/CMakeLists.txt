# A project outside the tree that uses an installed Duet through find_package.
cmake_minimum_required(VERSION 3.22)
project(duet_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(duet 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE duet::planners)
