cmake_minimum_required(VERSION 3.16)
project(diffusion_facilitator VERSION 0.1.0 LANGUAGES C CXX)

# The package builds as a plain CMake project that catkin's macros drive: scripts/build.sh runs
# `cmake -S . -B build`, and catkin lays out the devel space in build/devel. Tests run with ctest
# (GoogleTest for the core, rostest for the nodes), so catkin's own test machinery is not needed.
set(CATKIN_ENABLE_TESTING OFF CACHE BOOL "tests are registered with ctest directly" FORCE)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs geometry_msgs tf2 tf2_ros urdf cv_bridge image_transport rosbag
  message_generation)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn highgui)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Torch REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(urdfdom REQUIRED)

file(GLOB MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg CONFIGURE_DEPENDS msg/*.msg)
add_message_files(FILES ${MSG_FILES})
generate_messages(DEPENDENCIES std_msgs sensor_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES df_core df_learning df_ros
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs tf2 tf2_ros urdf cv_bridge image_transport rosbag
                 message_runtime)

# Software version recorded in sessions, datasets and checkpoints.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE DF_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DF_GIT_VERSION)
  set(DF_GIT_VERSION "unknown")
endif()

# --- computing core: no ROS, no torch ------------------------------------------------------------
# Each folder of src/core is one module; a new file is picked up without editing this list.
file(GLOB DF_CORE_SOURCES CONFIGURE_DEPENDS src/core/*/*.cpp)
add_library(df_core ${DF_CORE_SOURCES})
target_include_directories(df_core PUBLIC include ${HDF5_INCLUDE_DIRS})
target_compile_definitions(df_core PUBLIC DF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# Only this file sees the version, so a commit does not rebuild the whole core (see software_version.h).
set_source_files_properties(src/core/config/software_version.cpp PROPERTIES
  COMPILE_DEFINITIONS DF_SOFTWARE_VERSION="${PROJECT_VERSION}-${DF_GIT_VERSION}")
target_link_libraries(df_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
                                     ${HDF5_C_LIBRARIES} Threads::Threads urdfdom::urdfdom_model)

# --- learning core: torch modules, samplers, trainer, policy (still no ROS) -------------------------
file(GLOB DF_LEARNING_SOURCES CONFIGURE_DEPENDS src/core/learning/*/*.cpp)
if(DF_LEARNING_SOURCES)
  add_library(df_learning ${DF_LEARNING_SOURCES})
else()
  add_library(df_learning INTERFACE)
endif()
if(DF_LEARNING_SOURCES)
  target_link_libraries(df_learning PUBLIC df_core ${TORCH_LIBRARIES})
else()
  target_link_libraries(df_learning INTERFACE df_core ${TORCH_LIBRARIES})
endif()

# --- ROS layer: one class per node, converting messages and calling the core -------------------------
file(GLOB DF_ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
add_library(df_ros ${DF_ROS_SOURCES})
target_include_directories(df_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(df_ros PUBLIC df_core df_learning ${catkin_LIBRARIES} urdfdom::urdfdom_model)
add_dependencies(df_ros ${PROJECT_NAME}_generate_messages_cpp)

# Nodes: src/nodes/<name>.cpp -> executable <name>.
file(GLOB DF_NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*.cpp)
foreach(src ${DF_NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_ros)
endforeach()

# Offline tools: tools/<name>.cpp -> executable <name>; they link only the core.
file(GLOB DF_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
foreach(src ${DF_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_core df_learning)
endforeach()

# Benchmarks: benchmark/<name>.cpp -> executable <name> (Google Benchmark).
file(GLOB DF_BENCH_SOURCES CONFIGURE_DEPENDS benchmark/*.cpp)
foreach(src ${DF_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_core df_learning benchmark::benchmark benchmark::benchmark_main)
endforeach()

# --- tests ------------------------------------------------------------------------------------------
enable_testing()
# Unit tests: test/unit/<name>.cpp -> executable <name>, one ctest test per executable (each process
# loads libtorch, so a process per GoogleTest case would spend most of the run starting up).
file(GLOB DF_UNIT_TESTS CONFIGURE_DEPENDS test/unit/*.cpp)
foreach(src ${DF_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_core df_learning GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endforeach()

# Tests of the ROS layer's plain classes (conversions, bag writing) that need no roscore:
# test/ros_unit/<name>.cpp -> executable <name>.
file(GLOB DF_ROS_UNIT_TESTS CONFIGURE_DEPENDS test/ros_unit/*.cpp)
foreach(src ${DF_ROS_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_ros GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endforeach()

# rostest checkers: test/rostest/<name>.cpp -> executable <name>, a gtest run as a test node.
file(GLOB DF_ROSTEST_NODES CONFIGURE_DEPENDS test/rostest/*.cpp)
foreach(src ${DF_ROSTEST_NODES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} df_ros GTest::gtest)
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
endforeach()

# rostests: test/rostest/<name>.test, run through the devel space's environment, one master at a time.
# Not `rostest --text`: in text mode rostest does not read the test nodes' results and exits 0 even when
# a gtest checker fails; without it, it prints a summary and exits non-zero on any failure.
file(GLOB DF_ROSTESTS CONFIGURE_DEPENDS test/rostest/*.test)
foreach(launch ${DF_ROSTESTS})
  get_filename_component(name ${launch} NAME_WE)
  add_test(NAME rostest_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/with-devel-env.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run-rostest.sh ${name}.test)
  set_tests_properties(rostest_${name} PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
endforeach()

# The fault-injection suite: the built tools and retarget_node against bad input, full disks, kills and a
# burst of actions (test/fault/; it starts its own rostest, hence serial). Prints one summary line.
add_test(NAME fault_injection
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/with-devel-env.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/test/fault/fault_injection.sh ${CMAKE_BINARY_DIR})
set_tests_properties(fault_injection PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)

# An install space has the libraries, the nodes and the tools (rosrun finds them there as in devel).
install(TARGETS df_core df_learning df_ros
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
foreach(src ${DF_NODE_SOURCES} ${DF_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config urdf msg DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
