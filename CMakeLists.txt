cmake_minimum_required(VERSION 3.25)
project(hilstation VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The board firmware (firmware/) is C11, built for the host here and for the AVR by
# scripts/build-firmware.sh.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(HILSTATION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HILSTATION_WERROR "Treat warnings in project code as errors" OFF)
option(HILSTATION_BENCH "Build the benchmarks in bench/" ON)

# Every project target gets these through hilstation_warnings; third-party headers are
# SYSTEM includes, so "no warnings" means no warnings in our code.
add_library(hilstation_warnings INTERFACE)
target_compile_options(hilstation_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(HILSTATION_WERROR)
  target_compile_options(hilstation_warnings INTERFACE -Werror)
endif()
if(HILSTATION_SANITIZE)
  # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ (std::regex, std::function)
  # once ASan instruments it; the plain build keeps the warning.
  # UBSan's null, alignment, object-size and vptr checks are left to ASan, which reports a null
  # dereference (SEGV at address 0), out-of-bounds access and use-after-free with a stack, and
  # x86 does not fault on alignment. They were ~40 % of the instrumented build's compile time
  # (daemon/cli/emulate_command.cpp: 33 s -> 19 s at -O1); the other UBSan checks (signed overflow,
  # shifts, bounds, bool/enum loads, division, pointer overflow, return, unreachable) stay.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment,object-size,vptr
                      -fno-omit-frame-pointer -fno-sanitize-recover=all
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d freetype)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(libserialport REQUIRED IMPORTED_TARGET libserialport)

# hilstation_library(<folder> [PUBLIC deps...]): one static library per source folder, named
# hilstation_<folder with / as _> (daemon/core -> hilstation_daemon_core), built from every .cpp
# directly in it (a subfolder is a library of its own). Includes are rooted at the source tree.
# The PUBLIC dependencies are the layering (docs/architecture.md): a folder links only the
# libraries below it, and tests/layering checks that its includes keep to them.
function(hilstation_library folder)
  string(REPLACE "/" "_" name "hilstation_${folder}")
  set_property(GLOBAL APPEND PROPERTY HILSTATION_LIBRARIES ${name})
  set_property(GLOBAL PROPERTY HILSTATION_FOLDER_${name} ${folder})
  set_property(GLOBAL PROPERTY HILSTATION_LINKS_${name} ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN} PRIVATE hilstation_warnings)
  else()  # a header-only folder still takes its place in the layering
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# Dependencies flow one way (docs/architecture.md):
# protocol, timing, sim -> controllers -> vision -> drivers -> daemon; firmware/ includes nothing
# of the C++ tree.
add_subdirectory(firmware)
add_subdirectory(protocol)
add_subdirectory(timing)
add_subdirectory(sim)
add_subdirectory(controllers)
add_subdirectory(vision)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(packaging)

# The link graph between the project's libraries, "folder: linked folders" a line, for the
# layering test (tests/layering): it holds every include to these links.
get_property(libraries GLOBAL PROPERTY HILSTATION_LIBRARIES)
set(layers "")
foreach(library ${libraries})
  get_property(folder GLOBAL PROPERTY HILSTATION_FOLDER_${library})
  get_property(links GLOBAL PROPERTY HILSTATION_LINKS_${library})
  set(linked "")
  foreach(link ${links})
    if(link MATCHES "^hilstation_")
      get_property(linked_folder GLOBAL PROPERTY HILSTATION_FOLDER_${link})
      string(APPEND linked " ${linked_folder}")
    endif()
  endforeach()
  string(APPEND layers "${folder}:${linked}\n")
endforeach()
file(WRITE ${PROJECT_BINARY_DIR}/layers.txt "${layers}")

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HILSTATION_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
