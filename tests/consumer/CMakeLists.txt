# An outside project that uses an installed kinoatlas (tests/consumer_test.sh).
cmake_minimum_required(VERSION 3.25)
project(kinoatlas_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(kinoatlas CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE kinoatlas::kinoatlas)
