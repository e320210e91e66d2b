cmake_minimum_required(VERSION 3.16)
project(diffusion_facilitator VERSION 0.1.0 LANGUAGES C CXX)

# A package of a catkin workspace (scripts/build.sh makes one in build/ and runs catkin_make there; any
# catkin_make or catkin build workspace does the same). Everything set here stays in this package's scope:
# no cache variable is forced, so other packages of a shared workspace keep their own settings.

# scripts/ holds the repository's own workflow (install, build, test, the main job); they act on a checkout, so
# an install space has no use for them.
#catkin_lint: ignore uninstalled_script

# Without a build type (catkin_make's default) the package is still built optimised: libtorch and Eigen at -O0
# are about ten times slower, which no node here can afford.
if(NOT CMAKE_BUILD_TYPE)
  add_compile_options(-O2 -g)
  add_compile_definitions(NDEBUG)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Build options of this package (as ggml's GGML_* options): off by default, set with -D on the catkin_make or
# cmake line, or through the environment variable of the same name for scripts/build.sh. CI builds with
# DIFFUSION_FACILITATOR_WARNINGS_AS_ERRORS=ON; scripts/sanitize.sh builds a workspace of its own with
# DIFFUSION_FACILITATOR_SANITIZE=ON and runs the unit tests there.
# (The names carry the package name in capitals, as CMake options are written; catkin_lint looks for it in
# lower case only.)
#catkin_lint: ignore_once global_var_collision
option(DIFFUSION_FACILITATOR_WARNINGS_AS_ERRORS "Fail the build on any compiler warning of this package's code" OFF)
#catkin_lint: ignore_once global_var_collision
option(DIFFUSION_FACILITATOR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (a build of its own)" OFF)
if(DIFFUSION_FACILITATOR_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()
if(DIFFUSION_FACILITATOR_SANITIZE)
  # Every UB finding is an error (no recovery), so a test that trips one fails; frame pointers for readable
  # stacks. libtorch, OpenCV and ROS are not instrumented: findings inside them are not reported.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(catkin REQUIRED COMPONENTS
  cv_bridge diagnostic_updater geometry_msgs image_transport message_generation nodelet pluginlib rosbag roscpp
  sensor_msgs std_msgs tf2 tf2_ros trajectory_msgs urdf visualization_msgs)
find_package(OpenCV 4 REQUIRED COMPONENTS core dnn highgui imgcodecs imgproc video videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Torch REQUIRED)
find_package(Threads REQUIRED)
# urdfdom through its pkg-config file: Debian also ships it as a ROS package (/usr/share/urdfdom), so a
# find_package() of it asks for a build_depend on `urdfdom`, which is not a rosdep key (liburdfdom-dev is).
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

file(GLOB MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg CONFIGURE_DEPENDS msg/*.msg)
add_message_files(FILES ${MSG_FILES})
generate_messages(DEPENDENCIES geometry_msgs sensor_msgs std_msgs)

# The modules, bottom layer first; each is one library (see "Modules" below). Target names are the installed
# names (catkin_package's LIBRARIES needs that) and carry the package name, so that they cannot clash with
# another package's targets in a shared workspace.
set(DF_MODULES config pose session sim observation estimation policy retarget dataset evaluation learning ros)
set(DF_MODULE_LIBRARIES)
foreach(module ${DF_MODULES})
  list(APPEND DF_MODULE_LIBRARIES ${PROJECT_NAME}_${module})
endforeach()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${DF_MODULE_LIBRARIES}
  CATKIN_DEPENDS cv_bridge diagnostic_updater geometry_msgs image_transport message_runtime nodelet pluginlib
                 rosbag roscpp sensor_msgs std_msgs tf2 tf2_ros trajectory_msgs urdf visualization_msgs
  DEPENDS OpenCV)

# Software version recorded in sessions, datasets and checkpoints.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE DF_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DF_GIT_VERSION)
  set(DF_GIT_VERSION "unknown")
endif()

include_directories(SYSTEM ${catkin_INCLUDE_DIRS})

# df_executable(NAME SOURCE LIBRARIES...): executable target ${PROJECT_NAME}_NAME whose file is still called
# NAME (what rosrun, launch files and the scripts use).
function(df_executable name source)
  add_executable(${PROJECT_NAME}_${name} ${source})
  set_target_properties(${PROJECT_NAME}_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(${PROJECT_NAME}_${name} ${ARGN})
endfunction()

# --- modules ---------------------------------------------------------------------------------------
# df_module(NAME FOLDER DEPENDS <modules> LIBRARIES <external libraries>): the library ${PROJECT_NAME}_NAME
# built from FOLDER's sources (FOLDER/*.cpp and one level below; a new file joins without editing this
# list), its public headers under include/diffusion_facilitator/<FOLDER without src/>, its private headers
# beside its sources. The build enforces the layering in two ways:
# - each library links only the modules it names, with --no-undefined: using another module's code fails
#   to link;
# - before it compiles, cmake/check_module_includes.cmake reads every #include of the module's files: a
#   header of a module it does not depend on (directly or through one it names), or another module's
#   private header, fails the build with the file and the line.
#
# A module NAME has sources FOLDER/*.cpp and FOLDER/*/*.cpp; public headers under
# include/diffusion_facilitator/<FOLDER without "src/">/ (for config also core/errors.h, for ros also the
# generated messages, diffusion_facilitator/<Message>.h); private headers FOLDER/**.h, included as
# "<FOLDER without src/>/<name>.h" (src/ is on its private include path, and on that of the unit tests).
# Each library is installed by df_module itself (catkin_lint, which does not run CMake functions, would not
# know the targets a function makes).
include(cmake/module_boundaries.cmake)

# The computing core (src/core): no ROS, no torch.
df_module(config src/core/config LIBRARIES ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json)
df_module(pose src/core/pose DEPENDS config LIBRARIES Eigen3::Eigen Threads::Threads)
df_module(session src/core/session DEPENDS pose)
df_module(sim src/core/sim DEPENDS session)
df_module(observation src/core/observation DEPENDS pose)
df_module(estimation src/core/estimation DEPENDS session)
df_module(policy src/core/policy DEPENDS observation)
df_module(retarget src/core/retarget DEPENDS pose LIBRARIES PkgConfig::URDFDOM)
df_module(dataset src/core/dataset DEPENDS observation session LIBRARIES ${HDF5_C_LIBRARIES})
target_include_directories(${PROJECT_NAME}_dataset SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
df_module(evaluation src/core/evaluation DEPENDS dataset policy retarget)
# The learning core (src/learning): torch modules, samplers, trainer, the trained policy; still no ROS.
df_module(learning src/learning DEPENDS dataset policy LIBRARIES ${TORCH_LIBRARIES})
# The ROS layer: one class per node, converting messages and calling the core.
df_module(ros src/ros DEPENDS estimation learning retarget LIBRARIES ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros ${${PROJECT_NAME}_EXPORTED_TARGETS})
df_check_module_list()

target_compile_definitions(${PROJECT_NAME}_config PUBLIC DF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# Only this file sees the version, so a commit does not rebuild the whole core (see software_version.h).
set_source_files_properties(src/core/config/software_version.cpp PROPERTIES
  COMPILE_DEFINITIONS DF_SOFTWARE_VERSION="${PROJECT_VERSION}-${DF_GIT_VERSION}")

# The core and learning modules, for the offline tools, benchmarks and unit tests.
set(DF_CORE_LIBS)
foreach(module ${DF_MODULES})
  if(NOT module STREQUAL "ros" AND NOT module STREQUAL "learning")
    list(APPEND DF_CORE_LIBS ${PROJECT_NAME}_${module})
  endif()
endforeach()
set(DF_LEARNING_LIB ${PROJECT_NAME}_learning)
set(DF_ROS_LIB ${PROJECT_NAME}_ros)

# Nodes: src/nodes/<name>.cpp -> executable <name>.
file(GLOB DF_NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*.cpp)
# A node's main is the ROS layer's: it may use the layer's private headers (src/ros/*.h).
df_check_includes(nodes FILES ${DF_NODE_SOURCES} MODULES ros PRIVATE ros)
foreach(src ${DF_NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  df_executable(${name} ${src} ${DF_ROS_LIB})
  target_include_directories(${PROJECT_NAME}_${name} PRIVATE src)
  add_dependencies(${PROJECT_NAME}_${name} ${DF_LAST_INCLUDE_CHECK})
endforeach()

# Nodelets: capture and pose loadable into one process (src/nodelets; nodelet_plugins.xml names them).
file(GLOB DF_NODELET_SOURCES CONFIGURE_DEPENDS src/nodelets/*.cpp)
df_check_includes(nodelets FILES ${DF_NODELET_SOURCES} MODULES ros PRIVATE ros)
add_library(${PROJECT_NAME}_nodelets SHARED ${DF_NODELET_SOURCES})
target_link_libraries(${PROJECT_NAME}_nodelets ${DF_ROS_LIB} ${catkin_LIBRARIES})
target_include_directories(${PROJECT_NAME}_nodelets PRIVATE include src)
add_dependencies(${PROJECT_NAME}_nodelets ${DF_LAST_INCLUDE_CHECK})
install(TARGETS ${PROJECT_NAME}_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Offline tools: tools/<name>.cpp -> executable <name>; they link only the core.
file(GLOB DF_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
df_check_includes(tools FILES ${DF_TOOL_SOURCES} MODULES estimation evaluation learning retarget sim)
foreach(src ${DF_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  df_executable(${name} ${src} ${DF_CORE_LIBS} ${DF_LEARNING_LIB})
  add_dependencies(${PROJECT_NAME}_${name} ${DF_LAST_INCLUDE_CHECK})
endforeach()

# An install space has the libraries, the nodes, the tools, the headers and what the launch files read.
set(DF_INSTALLED_EXECUTABLES)
foreach(src ${DF_NODE_SOURCES} ${DF_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  list(APPEND DF_INSTALLED_EXECUTABLES ${PROJECT_NAME}_${name})
endforeach()
install(TARGETS ${DF_INSTALLED_EXECUTABLES} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# "folder/.": the folder's files, also where the folder is a link (scripts/build.sh's workspace), which
# install(DIRECTORY folder) would copy as a link back into the checkout.
install(DIRECTORY include/${PROJECT_NAME}/. DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
foreach(dir config launch urdf)
  install(DIRECTORY ${dir}/. DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/${dir})
endforeach()

# --- tests and benchmarks (catkin's switch: -DCATKIN_ENABLE_TESTING=OFF builds neither) ----------------
# They are built by the `tests` target (`catkin_make tests`, `catkin_make run_tests`; scripts/test.sh) and
# run by `catkin_make run_tests` or by ctest in the build space. Each is registered through
# catkin_run_tests_target, so both runners see the same tests and write junit results.
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)

  # df_test(TYPE NAME TIMEOUT COMMAND): a test run by run_tests and ctest, with its junit file in the
  # package's test results.
  function(df_test type name timeout command)
    set(results ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${type}-${name}.xml)
    string(REPLACE "@RESULTS@" "${results}" command "${command}")
    catkin_run_tests_target(${type} ${name} ${type}-${name}.xml COMMAND "${command}" ${ARGN})
    set_tests_properties(_ctest_${PROJECT_NAME}_${type}_${name} PROPERTIES TIMEOUT ${timeout})
  endfunction()

  # df_gtest(NAME SOURCE LIBRARIES...): a GoogleTest executable NAME (target ${PROJECT_NAME}_NAME), one test
  # per executable (each process loads libtorch, so a process per case would spend the run starting up).
  function(df_gtest name source)
    set(target ${PROJECT_NAME}_${name})
    df_executable(${name} ${source} ${ARGN} GTest::gtest GTest::gtest_main)
    set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL ON)
    target_compile_definitions(${target} PRIVATE DF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
    # Some tests read or corrupt HDF5 files directly.
    target_include_directories(${target} SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
    # Unit tests may test a module's private parts (src/<module>/*.h).
    target_include_directories(${target} PRIVATE src)
    add_dependencies(tests ${target})
    df_test(gtest ${name} 900 "$<TARGET_FILE:${target}> --gtest_color=no --gtest_output=xml:@RESULTS@"
            DEPENDENCIES ${target})
  endfunction()

  # Unit tests of the core: test/unit/<name>.cpp. Only a test that includes the learning core (or libtorch)
  # links it: the others neither load libtorch at start-up nor could use it unnoticed.
  file(GLOB DF_UNIT_TESTS CONFIGURE_DEPENDS test/unit/*.cpp)
  foreach(src ${DF_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    file(STRINGS ${src} uses_learning REGEX "#include [<\"](diffusion_facilitator/learning/|torch/|learnable_session|learning_test_session)")
    if(uses_learning)
      df_gtest(${name} ${src} ${DF_CORE_LIBS} ${DF_LEARNING_LIB})
    else()
      df_gtest(${name} ${src} ${DF_CORE_LIBS})
    endif()
  endforeach()

  # Tests of the ROS layer's plain classes (conversions, bag writing) that need no roscore: test/ros_unit/.
  file(GLOB DF_ROS_UNIT_TESTS CONFIGURE_DEPENDS test/ros_unit/*.cpp)
  foreach(src ${DF_ROS_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    df_gtest(${name} ${src} ${DF_ROS_LIB} ${DF_CORE_LIBS})
  endforeach()

  # rostest checkers and fixture makers: test/rostest/<name>.cpp -> executable <name>, a gtest run as a test
  # node (or the fixture writer the .test files call).
  file(GLOB DF_ROSTEST_NODES CONFIGURE_DEPENDS test/rostest/*.cpp)
  set(DF_ROSTEST_TARGETS)
  foreach(src ${DF_ROSTEST_NODES})
    get_filename_component(name ${src} NAME_WE)
    df_executable(${name} ${src} ${DF_ROS_LIB} ${DF_CORE_LIBS} GTest::gtest)
    set_target_properties(${PROJECT_NAME}_${name} PROPERTIES EXCLUDE_FROM_ALL ON)
    add_dependencies(tests ${PROJECT_NAME}_${name})
    list(APPEND DF_ROSTEST_TARGETS ${PROJECT_NAME}_${name})
  endforeach()

  # rostests: test/rostest/<name>.test, one master at a time (they share rostest's port). Under ctest their
  # logs and fixtures go to the build space (run_tests leaves ROS_HOME as the user has it).
  # and PATH is Debian's (its python3 for the ROS python nodes such as hztest), however ctest is started.
  set(DF_TEST_ROS_HOME ${CMAKE_BINARY_DIR}/ros_home)
  set(DF_TEST_ENVIRONMENT "ROS_HOME=${DF_TEST_ROS_HOME}" "PATH=/usr/bin:/bin:/usr/sbin:/sbin")
  file(GLOB DF_ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS test/rostest/*.test)
  foreach(launch ${DF_ROSTESTS})
    add_rostest(${launch} DEPENDENCIES ${DF_ROSTEST_TARGETS} ${DF_INSTALLED_EXECUTABLES})
    string(REPLACE "/" "_" test_name ${launch})
    set_tests_properties(_ctest_${PROJECT_NAME}_rostest_${test_name} PROPERTIES RUN_SERIAL TRUE TIMEOUT 600
                         ENVIRONMENT "${DF_TEST_ENVIRONMENT}")
  endforeach()

  # The fault-injection suite: the built tools and retarget_node against bad input, full disks, kills and a
  # burst of actions (test/fault/; it starts its own rostest, hence serial). Prints one summary line.
  df_test(fault injection 1200
          "${CMAKE_CURRENT_SOURCE_DIR}/test/fault/fault_injection.sh ${CATKIN_DEVEL_PREFIX} @RESULTS@"
          DEPENDENCIES ${DF_ROSTEST_TARGETS} ${DF_INSTALLED_EXECUTABLES})
  set_tests_properties(_ctest_${PROJECT_NAME}_fault_injection PROPERTIES RUN_SERIAL TRUE
                       ENVIRONMENT "${DF_TEST_ENVIRONMENT}")

  # The experiment's report generator (scripts/make-report.py) on a fake run folder.
  df_test(report make_report 120 "${CMAKE_CURRENT_SOURCE_DIR}/test/report/run_report_test.sh @RESULTS@")

  # The devel and the install space as a ROS user meets them: rospack, rosrun, roslaunch (test/ros_spaces/).
  df_test(spaces ros_spaces 300
          "${CMAKE_CURRENT_SOURCE_DIR}/test/ros_spaces/check_ros_spaces.sh ${CATKIN_DEVEL_PREFIX} ${CMAKE_BINARY_DIR} ${CMAKE_INSTALL_PREFIX} @RESULTS@"
          DEPENDENCIES ${DF_INSTALLED_EXECUTABLES})
  set_tests_properties(_ctest_${PROJECT_NAME}_spaces_ros_spaces PROPERTIES RUN_SERIAL TRUE
                       ENVIRONMENT "${DF_TEST_ENVIRONMENT}")

  # The include check that keeps the modules' layering, on made-up files (test/module_boundaries/).
  df_test(lint module_boundaries 60
          "${CMAKE_CURRENT_SOURCE_DIR}/test/module_boundaries/check_module_boundaries.sh ${CMAKE_CURRENT_SOURCE_DIR} @RESULTS@")

  # The package as catkin_lint sees it (-W2: errors, warnings and notices; none may be reported).
  find_program(CATKIN_LINT catkin_lint)
  if(CATKIN_LINT)
    df_test(lint catkin_lint 120
            "${CMAKE_CURRENT_SOURCE_DIR}/scripts/catkin-lint.sh ${CMAKE_CURRENT_SOURCE_DIR} @RESULTS@")
  else()
    message(WARNING "catkin_lint not found (Debian package catkin-lint): the lint test is not registered")
  endif()

  # Benchmarks: benchmark/<name>.cpp -> executable <name> (Google Benchmark), built with the tests.
  file(GLOB DF_BENCH_SOURCES CONFIGURE_DEPENDS benchmark/*.cpp)
  set(DF_BENCHMARK_TARGETS)
  foreach(src ${DF_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    df_executable(${name} ${src} ${DF_CORE_LIBS} ${DF_LEARNING_LIB} benchmark::benchmark benchmark::benchmark_main)
    set_target_properties(${PROJECT_NAME}_${name} PROPERTIES EXCLUDE_FROM_ALL ON)
    # A benchmark may time a module's private parts (src/<module>/*.h), as unit tests may test them.
    target_include_directories(${PROJECT_NAME}_${name} PRIVATE src)
    add_dependencies(tests ${PROJECT_NAME}_${name})
    list(APPEND DF_BENCHMARK_TARGETS ${PROJECT_NAME}_${name})
  endforeach()

  # The README's main job (scripts/run-experiment.sh) end to end at a tiny size, run again and resumed
  # (test/experiment/; about two minutes). Part 1 times the stages with the benchmarks above.
  df_test(experiment main_job_smoke 900
          "${CMAKE_CURRENT_SOURCE_DIR}/test/experiment/run_main_job_smoke.sh ${CATKIN_DEVEL_PREFIX} @RESULTS@"
          DEPENDENCIES ${DF_INSTALLED_EXECUTABLES} ${DF_BENCHMARK_TARGETS})
  set_tests_properties(_ctest_${PROJECT_NAME}_experiment_main_job_smoke PROPERTIES
                       ENVIRONMENT "PATH=/usr/bin:/bin:/usr/sbin:/sbin")
endif()
