# A tiny consumer of the installed coopmanip package: configured with find_package against the install tree
# by tests/package/check_install.cmake, as a user's project would be.
cmake_minimum_required(VERSION 3.25)
project(coopmanip_consumer LANGUAGES CXX)
find_package(coopmanip 0.1 REQUIRED CONFIG)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE coopmanip::coopmanip)
