# The module libraries and the include check that keeps their layering; included by CMakeLists.txt, which
# says what a module is (see "Modules" there). df_module(NAME FOLDER DEPENDS ... LIBRARIES ...) makes,
# links, installs and checks one module; df_check_includes checks any set of files (the nodes, the tools).

set(DF_MODULE_CHECK_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/check_module_includes.cmake)
set(DF_MODULE_CHECK_DIR ${CMAKE_CURRENT_BINARY_DIR}/module_boundaries)

# The include prefixes a module's own files are allowed (its public and private headers).
function(df_module_own_prefixes module folder out)
  string(REGEX REPLACE "^src/" "" relative ${folder})
  set(prefixes "diffusion_facilitator/${relative}/" "${relative}/")
  if(module STREQUAL "config")
    list(APPEND prefixes "diffusion_facilitator/core/errors.h")
  elseif(module STREQUAL "ros")
    # Generated message headers: diffusion_facilitator/People.h, ...
    list(APPEND prefixes "diffusion_facilitator/[A-Z]")
  endif()
  set(${out} ${prefixes} PARENT_SCOPE)
endfunction()

# df_check_includes(NAME FILES <files> MODULES <modules> [PRIVATE <modules>]): FILES may include the public
# headers of MODULES and of everything they depend on, and the private headers of the PRIVATE modules (a
# module's own, or for a node's main the ROS layer's). The check runs at build time, before the module
# compiles, so an edit is checked without re-running CMake.
function(df_check_includes name)
  cmake_parse_arguments(C "" "" "FILES;MODULES;PRIVATE" ${ARGN})
  set(files ${C_FILES})
  set(allowed)
  set(private)
  foreach(module ${C_MODULES})
    get_property(closure GLOBAL PROPERTY DF_MODULE_CLOSURE_${module})
    foreach(dependency ${module} ${closure})
      get_property(public GLOBAL PROPERTY DF_MODULE_PUBLIC_${dependency})
      list(APPEND allowed ${public})
    endforeach()
  endforeach()
  foreach(module ${C_PRIVATE})
    get_property(own_private GLOBAL PROPERTY DF_MODULE_PRIVATE_${module})
    list(APPEND private ${own_private})
  endforeach()
  list(REMOVE_DUPLICATES allowed)
  set(check_file ${DF_MODULE_CHECK_DIR}/${name}.cmake)
  set(stamp ${DF_MODULE_CHECK_DIR}/${name}.stamp)
  # The lists go through a file: a -D argument would split them at the semicolons.
  file(WRITE ${check_file}.in
       "set(DF_CHECK_NAME \"${name}\")\nset(DF_CHECK_DEPENDS \"${C_MODULES}\")\nset(DF_CHECK_FILES \"${files}\")\n"
       "set(DF_CHECK_ALLOWED \"${allowed}\")\nset(DF_CHECK_PRIVATE \"${private}\")\n"
       "set(DF_CHECK_STAMP \"${stamp}\")\n")
  configure_file(${check_file}.in ${check_file} COPYONLY)
  add_custom_command(OUTPUT ${stamp}
                     COMMAND ${CMAKE_COMMAND} -DDF_CHECK_LISTS=${check_file} -P ${DF_MODULE_CHECK_SCRIPT}
                     DEPENDS ${files} ${check_file} ${DF_MODULE_CHECK_SCRIPT}
                     COMMENT "Checking the includes of ${name} against its declared modules"
                     VERBATIM)
  add_custom_target(${PROJECT_NAME}_${name}_includes DEPENDS ${stamp})
  set(DF_LAST_INCLUDE_CHECK ${PROJECT_NAME}_${name}_includes PARENT_SCOPE)
endfunction()

function(df_module name folder)
  cmake_parse_arguments(M "" "" "DEPENDS;LIBRARIES" ${ARGN})
  if(NOT name IN_LIST DF_MODULES)
    message(FATAL_ERROR "df_module(${name}): not in DF_MODULES (${DF_MODULES})")
  endif()
  set(target ${PROJECT_NAME}_${name})
  string(REGEX REPLACE "^src/" "" relative ${folder})
  file(GLOB sources CONFIGURE_DEPENDS ${folder}/*.cpp ${folder}/*/*.cpp)
  file(GLOB_RECURSE private_headers CONFIGURE_DEPENDS ${folder}/*.h)
  file(GLOB_RECURSE public_headers CONFIGURE_DEPENDS include/diffusion_facilitator/${relative}/*.h)
  if(name STREQUAL "config")
    list(APPEND public_headers ${CMAKE_CURRENT_SOURCE_DIR}/include/diffusion_facilitator/core/errors.h)
  endif()

  # Dependencies: those named and everything they depend on (a module may use what its dependencies
  # expose). Each must be declared before it is used, so the graph has no cycle.
  set(closure)
  foreach(dependency ${M_DEPENDS})
    if(NOT TARGET ${PROJECT_NAME}_${dependency})
      message(FATAL_ERROR "df_module(${name}): depends on ${dependency}, which is not declared before it")
    endif()
    get_property(dependency_closure GLOBAL PROPERTY DF_MODULE_CLOSURE_${dependency})
    list(APPEND closure ${dependency} ${dependency_closure})
  endforeach()
  list(REMOVE_DUPLICATES closure)
  df_module_own_prefixes(${name} ${folder} prefixes)
  list(GET prefixes 0 public_prefix)
  set_property(GLOBAL PROPERTY DF_MODULE_CLOSURE_${name} ${closure})
  set_property(GLOBAL PROPERTY DF_MODULE_PUBLIC_${name} ${public_prefix})
  if(name STREQUAL "config" OR name STREQUAL "ros")
    list(GET prefixes 2 extra_prefix)
    set_property(GLOBAL APPEND PROPERTY DF_MODULE_PUBLIC_${name} ${extra_prefix})
  endif()
  list(GET prefixes 1 private_prefix)
  set_property(GLOBAL PROPERTY DF_MODULE_PRIVATE_${name} ${private_prefix})

  add_library(${target} ${sources})
  target_include_directories(${target} PUBLIC include PRIVATE src)
  set(module_targets)
  foreach(dependency ${M_DEPENDS})
    list(APPEND module_targets ${PROJECT_NAME}_${dependency})
  endforeach()
  target_link_libraries(${target} PUBLIC ${module_targets} ${M_LIBRARIES})
  # A symbol of a module not linked is an error when this library is linked, not when a program is.
  target_link_options(${target} PRIVATE -Wl,--no-undefined)

  df_check_includes(${name} FILES ${sources} ${private_headers} MODULES ${name} PRIVATE ${name})
  add_dependencies(${target} ${DF_LAST_INCLUDE_CHECK})
  # An installed header cannot include one that is not installed.
  df_check_includes(${name}_public_headers FILES ${public_headers} MODULES ${name})
  add_dependencies(${target} ${DF_LAST_INCLUDE_CHECK})
  install(TARGETS ${target}
          ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
          LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
          RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
  set_property(GLOBAL APPEND PROPERTY DF_DECLARED_MODULES ${name})
endfunction()

# After the last df_module: every module of DF_MODULES was declared.
function(df_check_module_list)
  get_property(declared GLOBAL PROPERTY DF_DECLARED_MODULES)
  foreach(module ${DF_MODULES})
    if(NOT module IN_LIST declared)
      message(FATAL_ERROR "module ${module} is in DF_MODULES but has no df_module() call")
    endif()
  endforeach()
endfunction()
