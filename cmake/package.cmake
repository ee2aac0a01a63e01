# The installed package (README "Using leapcast as a library").
#
# Outside programs get one shared library, libleapcast, holding the Renderer API, its types and
# every backend of this build, behind the public headers of driver/include and nothing else. The
# backends' internals, SystemC, Verilator, TBB and Highway stay inside the library, so a program
# that uses it compiles with glm and C++20 only; no SystemC header reaches it, which is why the
# package exports no SC_CPLUSPLUS define (the C++17 ABI pin stays on leapcast_systemc, inside).
include(CMakePackageConfigHelpers)

add_library(leapcast_renderer SHARED $<TARGET_OBJECTS:leapcast_types>
                                     $<TARGET_OBJECTS:leapcast_driver>)
# The two object sets above are whole; the backends are pulled from their static libraries by
# the factory's references.
target_link_libraries(leapcast_renderer PRIVATE leapcast_driver)
target_link_libraries(leapcast_renderer INTERFACE glm::glm)
target_include_directories(leapcast_renderer INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/driver/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(leapcast_renderer INTERFACE cxx_std_20)
set_target_properties(leapcast_renderer PROPERTIES
  OUTPUT_NAME leapcast EXPORT_NAME renderer
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
add_library(leapcast::renderer ALIAS leapcast_renderer)

# The library exports the public API only: the classes of namespace leapcast (internals live in
# lower-case nested namespaces: sc, rtl, software, ...) and the free functions the public headers
# declare, whose names are read from those headers here, so a new one is exported without an
# edit. SystemC, TBB, nlohmann and the backends' own symbols stay inside.
file(GLOB LEAPCAST_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/driver/include/leapcast/*.hpp)
set(names "")
foreach(header IN LISTS LEAPCAST_PUBLIC_HEADERS)
  file(STRINGS ${header} lines REGEX "^[A-Za-z].*[ *&][a-z][a-z0-9_]*\\(")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "^(inline|using|return) " AND line MATCHES "[ *&]([a-z][a-z0-9_]*)\\(")
      list(APPEND names ${CMAKE_MATCH_1})
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES names)
list(SORT names)
# '?' stands for the '(' after the name (a version script glob cannot hold a parenthesis).
set(LEAPCAST_EXPORTED_FUNCTIONS "")
foreach(name IN LISTS names)
  string(APPEND LEAPCAST_EXPORTED_FUNCTIONS "      leapcast::${name}?*SEMICOLON\n")
endforeach()
string(REPLACE "SEMICOLON" ";" LEAPCAST_EXPORTED_FUNCTIONS "${LEAPCAST_EXPORTED_FUNCTIONS}")
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/libleapcast.map CONTENT [=[
{
  global:
    extern "C++" {
      leapcast::[A-Z]*;
      typeinfo?for?leapcast::[A-Z]*;
      typeinfo?name?for?leapcast::[A-Z]*;
      vtable?for?leapcast::[A-Z]*;
@LEAPCAST_EXPORTED_FUNCTIONS@    };
    # libsystemc refers to the program's sc_main; the model defines it inside the library.
    sc_main;
  local: *;
};
]=] @ONLY)
target_link_options(leapcast_renderer PRIVATE
  -Wl,--version-script=${PROJECT_BINARY_DIR}/libleapcast.map)
set_property(TARGET leapcast_renderer APPEND PROPERTY LINK_DEPENDS ${PROJECT_BINARY_DIR}/libleapcast.map)

# leapcast::hw names the hardware backends: it exists only in a package built with them, so a
# program that needs `systemc` and `rtl` fails at configure time, not at make_renderer().
set(LEAPCAST_EXPORT_TARGETS leapcast_renderer)
if(LEAPCAST_WITH_HW)
  add_library(leapcast_hw_backends INTERFACE)
  target_link_libraries(leapcast_hw_backends INTERFACE leapcast_renderer)
  target_compile_definitions(leapcast_hw_backends INTERFACE LEAPCAST_HAS_HW_BACKENDS=1)
  set_target_properties(leapcast_hw_backends PROPERTIES EXPORT_NAME hw)
  add_library(leapcast::hw ALIAS leapcast_hw_backends)
  list(APPEND LEAPCAST_EXPORT_TARGETS leapcast_hw_backends)
endif()

install(TARGETS ${LEAPCAST_EXPORT_TARGETS} EXPORT leapcast-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev)
# The public headers: the Renderer API and its types. Everything else is internal.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/driver/include/leapcast
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.hpp")

set(LEAPCAST_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/leapcast)
install(EXPORT leapcast-targets NAMESPACE leapcast:: DESTINATION ${LEAPCAST_CMAKE_DIR}
  COMPONENT dev)
set(LEAPCAST_HAS_HW ${LEAPCAST_WITH_HW})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/leapcast-config.cmake.in
  ${PROJECT_BINARY_DIR}/leapcast-config.cmake INSTALL_DESTINATION ${LEAPCAST_CMAKE_DIR})
# 0.x: minor versions may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/leapcast-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/leapcast-config.cmake
              ${PROJECT_BINARY_DIR}/leapcast-config-version.cmake
  DESTINATION ${LEAPCAST_CMAKE_DIR} COMPONENT dev)

# pkg-config: the same library and include folder; glm's own .pc supplies its flags. The prefix
# is found from the .pc file's own place, so `cmake --install --prefix` anywhere stays right.
file(RELATIVE_PATH LEAPCAST_PC_UP /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" LEAPCAST_PC_UP "${LEAPCAST_PC_UP}")
set(LEAPCAST_PC_HW "")
if(LEAPCAST_WITH_HW)
  set(LEAPCAST_PC_HW ", systemc, rtl")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/leapcast.pc.in ${PROJECT_BINARY_DIR}/leapcast.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/leapcast.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# CPack: `cpack -G DEB` in the build folder makes one .deb of everything installed.
set(CPACK_PACKAGE_NAME leapcast)
set(CPACK_PACKAGE_VENDOR "leapcast")
set(CPACK_PACKAGE_CONTACT "leapcast maintainers <leapcast@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Potential-field-assisted volume rendering for virtual endoscopy, with an accelerator model")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_INSTALL_DIRECTORY leapcast)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# dpkg-shlibdeps derives Depends from the shared libraries the binaries actually link.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The headers need glm; the Python module needs numpy and the interpreter it was built for.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libglm-dev")
if(LEAPCAST_PYTHON_VERSION)
  string(REGEX REPLACE "^([0-9]+)\\.([0-9]+)$" "\\1" LEAPCAST_PY_MAJOR "${LEAPCAST_PYTHON_VERSION}")
  string(REGEX REPLACE "^([0-9]+)\\.([0-9]+)$" "\\2" LEAPCAST_PY_MINOR "${LEAPCAST_PYTHON_VERSION}")
  math(EXPR LEAPCAST_PY_NEXT "${LEAPCAST_PY_MINOR} + 1")
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", python3 (>= ${LEAPCAST_PYTHON_VERSION}), "
         "python3 (<< ${LEAPCAST_PY_MAJOR}.${LEAPCAST_PY_NEXT}), python3-numpy")
endif()
set(CPACK_GENERATOR DEB)
include(CPack)
