# Injected with -DCMAKE_PROJECT_INCLUDE=... by tools/build_msgs.sh (never by softinduct_msgs itself).
#
# The ROS 2 PyPI wheels export CMake targets whose INTERFACE_INCLUDE_DIRECTORIES name folders on
# the wheel build host (/opt/python/cp3XX-cp3XX/...). CMake refuses imported targets with
# non-existent include paths at generation time. At the end of configuration this strips those
# paths from every imported target and adds the venv's Python and NumPy include folders instead.

function(softinduct_fix_wheel_include_dirs)
  get_property(_dirs GLOBAL PROPERTY SOFTINDUCT_TARGET_DIRS)
  set(_targets "")
  foreach(_dir IN LISTS _dirs)
    get_property(_imported DIRECTORY "${_dir}" PROPERTY IMPORTED_TARGETS)
    list(APPEND _targets ${_imported})
  endforeach()
  list(REMOVE_DUPLICATES _targets)
  foreach(_target IN LISTS _targets)
    get_target_property(_incs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _incs)
      continue()
    endif()
    set(_kept "")
    set(_changed FALSE)
    foreach(_inc IN LISTS _incs)
      if(_inc MATCHES "^/opt/python/" OR (IS_ABSOLUTE "${_inc}" AND NOT EXISTS "${_inc}"
         AND NOT _inc MATCHES "\\$<"))
        set(_changed TRUE)
      else()
        list(APPEND _kept "${_inc}")
      endif()
    endforeach()
    if(_changed)
      list(APPEND _kept ${SOFTINDUCT_PYTHON_INCLUDE_DIRS})
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endforeach()
endfunction()

# Remember every directory that may hold imported targets; fix them once configuration is done.
set_property(GLOBAL APPEND PROPERTY SOFTINDUCT_TARGET_DIRS "${CMAKE_CURRENT_SOURCE_DIR}")
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL softinduct_fix_wheel_include_dirs)
