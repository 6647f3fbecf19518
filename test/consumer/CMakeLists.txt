# A stand-alone consumer of an installed netcatch (test cli.install_consumer builds it against a
# temporary install prefix):
#   cmake -S test/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<netcatch install prefix>
cmake_minimum_required(VERSION 3.25)
project(netcatch_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(netcatch REQUIRED)
add_executable(netcatch_consumer main.cc)
target_link_libraries(netcatch_consumer PRIVATE netcatch::net)
