# host/ compiles against the public driver headers only (driver/include/leapcast/): every other
# header under driver/ belongs to one backend, the factory or the device programming, and may
# change with them. Run as a script at build time:
#   cmake -DHOST_DIR=... -DDRIVER_DIR=... -P check_host_includes.cmake
# Fails naming each host file and line that includes such a header. The include directories make
# the same rule hold for the compiler (the backends' folders are PRIVATE); this check also catches
# a relative path or a new PUBLIC folder.
cmake_minimum_required(VERSION 3.20)
if(NOT HOST_DIR OR NOT DRIVER_DIR)
  message(FATAL_ERROR "check_host_includes: give -DHOST_DIR and -DDRIVER_DIR")
endif()

# Every internal header under each name it can be included by: its path below its own folder
# and, for a header in some include/ folder, its path below that.
file(GLOB_RECURSE internal RELATIVE ${DRIVER_DIR} ${DRIVER_DIR}/*.hpp ${DRIVER_DIR}/*.h)
set(internal_names "")
foreach(h IN LISTS internal)
  if(h MATCHES "^include/")
    continue()
  endif()
  get_filename_component(name ${h} NAME)
  list(APPEND internal_names ${name})
  if(h MATCHES "/include/(.+)$")
    list(APPEND internal_names ${CMAKE_MATCH_1})
  endif()
endforeach()
list(REMOVE_DUPLICATES internal_names)

file(GLOB_RECURSE sources ${HOST_DIR}/*.cpp ${HOST_DIR}/*.hpp ${HOST_DIR}/*.h)
set(bad "")
foreach(src IN LISTS sources)
  file(STRINGS ${src} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]")
  get_filename_component(src_dir ${src} DIRECTORY)
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
      continue()
    endif()
    set(inc ${CMAKE_MATCH_1})
    # A path from the source's folder: bad if it leads into driver/ outside driver/include/;
    # otherwise a host header of that name beside the source is the host's own.
    set(is_bad FALSE)
    if(EXISTS ${src_dir}/${inc})
      get_filename_component(real ${src_dir}/${inc} REALPATH)
      if(real MATCHES "^${DRIVER_DIR}/" AND NOT real MATCHES "^${DRIVER_DIR}/include/")
        set(is_bad TRUE)
      endif()
    elseif(inc IN_LIST internal_names)
      set(is_bad TRUE)
    endif()
    if(is_bad)
      file(RELATIVE_PATH rel ${HOST_DIR} ${src})
      string(APPEND bad "\n  host/${rel}: #include \"${inc}\"")
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "host/ includes driver internals (use the public headers of "
                      "driver/include/leapcast/):${bad}")
endif()
