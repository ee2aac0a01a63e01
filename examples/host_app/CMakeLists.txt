# Built against an installed leapcast, never its build tree (examples/README.md).
cmake_minimum_required(VERSION 3.25)
project(leapcast_host_app LANGUAGES CXX)

find_package(leapcast 0.1 CONFIG REQUIRED)

add_executable(host_app main.cpp)
target_link_libraries(host_app PRIVATE leapcast::renderer)
target_compile_options(host_app PRIVATE -Wall -Wextra -Werror)
