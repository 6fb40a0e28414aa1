# Consumer of the installed CMake package (consumers.sh configures it with
# -DCMAKE_PREFIX_PATH=PREFIX).
cmake_minimum_required(VERSION 3.16)
project(mstfl_consumer C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
find_package(mstfl 0.1 REQUIRED)
add_compile_options(-Wall -Wextra -Werror)
add_executable(app consumer.c)
target_link_libraries(app PRIVATE mstfl::mstfl)
add_executable(app_static consumer.c)
target_link_libraries(app_static PRIVATE mstfl::static)
