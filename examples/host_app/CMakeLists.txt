# A host application built against an installed libilp:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<ilp prefix> && cmake --build build
#   build/host_app scene.obj goal.json [sensors] [candidates]
cmake_minimum_required(VERSION 3.16)
project(ilp_host_app LANGUAGES CXX)

find_package(ilp 0.1 CONFIG REQUIRED)

add_executable(host_app main.cpp)
target_link_libraries(host_app PRIVATE ilp::ilp)
# CMake's build RPATH already points at the installed libilp, so the program runs from its
# build folder as is. Installing it? Give it an INSTALL_RPATH (or install beside libilp).
