# A project outside the msfam tree that links the installed package (ctest install.consumer):
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B && B/consumer
cmake_minimum_required(VERSION 3.20)
project(msfam_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(msfam 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE msfam::sim)
