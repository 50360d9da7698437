# The C library of rimless, built from the generated sources in generated/<walker>/c/.
#
# Two ways in, one build:
#   * scikit-build-core (pip install ., python -m build) installs the shared library and the
#     run-time data into the Python package, rimless/_data/;
#   * C users (make install PREFIX=..., or cmake --install) get lib/librimless.so.<SOVERSION>,
#     lib/librimless.a, include/rimless/*.h, lib/pkgconfig/rimless.pc and a CMake package
#     (find_package(rimless) -> rimless::rimless).
cmake_minimum_required(VERSION 3.15...3.31)

# The version is written once, in rimless/_version.py.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/rimless/_version.py" _version_line REGEX "^__version__")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" RIMLESS_VERSION "${_version_line}")
# -O2, as the benchmarks were measured (CMake's Release default is -O3); set before project()
# so that a -DCMAKE_C_FLAGS_RELEASE=... of the user's still wins.
set(CMAKE_C_FLAGS_RELEASE "-O2" CACHE STRING "C flags of Release builds")
project(rimless VERSION ${RIMLESS_VERSION} DESCRIPTION "Stability of the semi-passive rimless wheel" LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
find_package(Threads REQUIRED)

option(RIMLESS_THREADS "Split batch calls over POSIX threads" ON)
option(RIMLESS_STATIC "Build the static library librimless.a as well" ON)

# One library holds every walker: generated/<walker>/c/ each (make codegen writes them; a walker's
# names carry its C prefix, so they never collide).
file(GLOB RIMLESS_WALKER_MANIFESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/generated/*/c/manifest.json")
set(RIMLESS_WALKERS "")
set(RIMLESS_C_DIRS "")
foreach(manifest IN LISTS RIMLESS_WALKER_MANIFESTS)
  get_filename_component(c_dir "${manifest}" DIRECTORY)
  get_filename_component(walker_dir "${c_dir}" DIRECTORY)
  get_filename_component(walker "${walker_dir}" NAME)
  list(APPEND RIMLESS_WALKERS "${walker}")
  list(APPEND RIMLESS_C_DIRS "${c_dir}")
endforeach()
if(NOT RIMLESS_WALKERS)
  message(FATAL_ERROR "no generated walker under generated/*/c/: run `make regen`")
endif()
file(GLOB RIMLESS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/generated/*/c/*.c")
# The public headers, the ones installed: they declare (RIMLESS_API) everything the library
# exports. CasADi's generated headers (*_casadi.h) are private to the sources: they declare
# hidden functions, which no user could link.
file(GLOB RIMLESS_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/generated/*/c/*.h")
list(FILTER RIMLESS_HEADERS EXCLUDE REGEX "_casadi\\.h$")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The sources are compiled once, position-independent, for the shared and the static library alike.
add_library(rimless_objects OBJECT ${RIMLESS_SOURCES})
set_target_properties(rimless_objects PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                                 POSITION_INDEPENDENT_CODE ON)
# The generated code is held to the strictest warnings; a new warning fails the build.
target_compile_options(rimless_objects PRIVATE -Wall -Wextra -Werror -pedantic)
target_include_directories(rimless_objects PRIVATE ${RIMLESS_C_DIRS})
if(RIMLESS_THREADS)
  target_link_libraries(rimless_objects PRIVATE Threads::Threads)
else()
  target_compile_definitions(rimless_objects PRIVATE RIMLESS_NO_THREADS)
endif()

# What a library built from those objects gives its users: the headers, threads, libm.
function(rimless_configure target)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME rimless)
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${RIMLESS_C_DIRS}>")
  if(RIMLESS_THREADS)
    target_link_libraries(${target} PUBLIC Threads::Threads)
  endif()
  # libm by name, not by the path found here, so that an installed package can be moved.
  if(UNIX AND NOT APPLE)
    target_link_libraries(${target} PUBLIC m)
  endif()
endfunction()

add_library(rimless SHARED $<TARGET_OBJECTS:rimless_objects>)
rimless_configure(rimless)
add_library(rimless::rimless ALIAS rimless)

if(SKBUILD)
  # The Python package: the library is opened by path (ctypes, casadi.external), so it carries no
  # SONAME version and no symlinks (wheels cannot hold them); everything the run time reads sits
  # beside it in rimless/_data/, found through importlib.resources.
  set(RIMLESS_DATA "${SKBUILD_PLATLIB_DIR}/rimless/_data")
  # The library's file name is the platform's (librimless.so, librimless.dylib): written here, where
  # it is known, for rimless._library to read.
  string(CONCAT RIMLESS_DATA_INIT
         "\"\"\"Run-time data of rimless: the compiled library, its manifest, the serialised CasADi\n"
         "Functions, the C headers and the paper's parameters (written by CMakeLists.txt).\"\"\"\n"
         "LIBRARY_FILE = \"$<TARGET_FILE_NAME:rimless>\"\n")
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_data_init.py" CONTENT "${RIMLESS_DATA_INIT}")
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_data_init.py" DESTINATION "${RIMLESS_DATA}" RENAME __init__.py)
  install(TARGETS rimless LIBRARY DESTINATION "${RIMLESS_DATA}")
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/params/paper.toml" DESTINATION "${RIMLESS_DATA}")
  install(FILES ${RIMLESS_HEADERS} DESTINATION "${RIMLESS_DATA}/include")
  # The `rimless` command: the package's own launcher, not a pip console script (whose `import re`
  # comes before any Ctrl-C handling); scikit-build-core points its shebang at the installing Python.
  install(PROGRAMS "${CMAKE_CURRENT_SOURCE_DIR}/rimless/_launcher.py" DESTINATION "${SKBUILD_SCRIPTS_DIR}"
          RENAME rimless)
  # Each walker's manifest and serialised Functions: rimless/_data/<walker>/.
  foreach(walker IN LISTS RIMLESS_WALKERS)
    install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/generated/${walker}/c/manifest.json"
            DESTINATION "${RIMLESS_DATA}/${walker}")
    install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/generated/${walker}/casadi/"
            DESTINATION "${RIMLESS_DATA}/${walker}/casadi")
  endforeach()
  return()
endif()

# ---- C users ----------------------------------------------------------------------------------
# 0.x releases may change the ABI in a minor release, so the SONAME carries major.minor.
set_target_properties(rimless PROPERTIES VERSION ${PROJECT_VERSION}
                                         SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set(RIMLESS_EXPORTED rimless)
if(RIMLESS_STATIC)
  add_library(rimless_static STATIC $<TARGET_OBJECTS:rimless_objects>)
  rimless_configure(rimless_static)
  list(APPEND RIMLESS_EXPORTED rimless_static)
endif()

install(TARGETS ${RIMLESS_EXPORTED} EXPORT rimlessTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rimless)
install(FILES ${RIMLESS_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rimless)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/licenses/rimless)

install(EXPORT rimlessTargets NAMESPACE rimless:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rimless)
# What the installed package and pkg-config file need of threads, as this build was configured.
if(RIMLESS_THREADS)
  set(RIMLESS_FIND_THREADS "find_dependency(Threads)")
  set(RIMLESS_PC_THREADS "-pthread")
else()
  set(RIMLESS_FIND_THREADS "")
  set(RIMLESS_PC_THREADS "")
endif()
configure_package_config_file(cmake/rimlessConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/rimlessConfig.cmake"
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rimless)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/rimlessConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/rimlessConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/rimlessConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rimless)

# pkg-config: paths relative to ${prefix}, so a relocated install still resolves.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(RIMLESS_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  set(RIMLESS_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(RIMLESS_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/rimless")
else()
  set(RIMLESS_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}/rimless")
endif()
configure_file(cmake/rimless.pc.in "${CMAKE_CURRENT_BINARY_DIR}/rimless.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/rimless.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
