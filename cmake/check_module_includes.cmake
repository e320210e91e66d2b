# Run by the build (cmake -P) for one module, tool set or node set: every #include of the project's own
# headers must be one the module may use (see module_boundaries.cmake). DF_CHECK_LISTS names a file that
# sets DF_CHECK_NAME, DF_CHECK_DEPENDS, DF_CHECK_FILES, DF_CHECK_ALLOWED, DF_CHECK_PRIVATE and DF_CHECK_STAMP.
include(${DF_CHECK_LISTS})

set(violations "")
foreach(file ${DF_CHECK_FILES})
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" header "${line}")
    # Only the project's own headers: its public ones and the private ones under src/.
    if(NOT header MATCHES "^(diffusion_facilitator/|core/|learning/|ros/)")
      continue()
    endif()
    set(ok FALSE)
    foreach(prefix ${DF_CHECK_ALLOWED} ${DF_CHECK_PRIVATE})
      if(header MATCHES "^${prefix}")
        set(ok TRUE)
        break()
      endif()
    endforeach()
    if(NOT ok)
      string(APPEND violations "  ${file}: #include \"${header}\"\n")
    endif()
  endforeach()
endforeach()

if(violations)
  message(FATAL_ERROR
          "${DF_CHECK_NAME} includes headers outside its declared modules (${DF_CHECK_DEPENDS} and what they "
          "depend on; private headers only of its own module):\n${violations}"
          "Declare the dependency in CMakeLists.txt (df_module ... DEPENDS) if it runs the right way, or move "
          "the code to the module it belongs in.")
endif()
file(WRITE ${DF_CHECK_STAMP} "")
