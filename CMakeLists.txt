cmake_minimum_required(VERSION 3.18)
# The version lives in pyproject.toml alone: scikit-build-core passes it, a plain CMake build reads it.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(SERVOTRAJ_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" SERVOTRAJ_VERSION REGEX "^version = \"[^\"]+\"$")
  string(REGEX REPLACE "^version = \"([^\"]+)\"$" "\\1" SERVOTRAJ_VERSION "${SERVOTRAJ_VERSION}")
endif()
project(servotraj VERSION ${SERVOTRAJ_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SERVOTRAJ_PYTHON "Build the pybind11 extension servotraj._core" ON)
option(SERVOTRAJ_TESTS "Build the C++ unit tests (doctest, CTest)" OFF)
option(SERVOTRAJ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SERVOTRAJ_BENCH "Build the C++ benchmark programs" OFF)

if(SERVOTRAJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned malloc, while Debian's prebuilt liborocos-kdl frees
  # with plain free(): a bad-free in KDL's solvers. glibc's malloc is 16-byte aligned on x86-64.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Debian's orocos_kdl config defines variables only; wrap the library in a target of our own.
find_package(orocos_kdl CONFIG REQUIRED)
find_library(SERVOTRAJ_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} orocos-kdl REQUIRED)
find_path(SERVOTRAJ_KDL_INCLUDE_DIR kdl/chain.hpp REQUIRED)
add_library(servotraj::kdl UNKNOWN IMPORTED)
set_target_properties(servotraj::kdl PROPERTIES
  IMPORTED_LOCATION "${SERVOTRAJ_KDL_LIBRARY}"
  INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${SERVOTRAJ_KDL_INCLUDE_DIR}"
  INTERFACE_INCLUDE_DIRECTORIES "${SERVOTRAJ_KDL_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES Eigen3::Eigen)

# One .cpp per concept; the glob keeps adding a concept a one-file change.
file(GLOB SERVOTRAJ_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(servotraj_core STATIC ${SERVOTRAJ_CORE_SOURCES})
target_include_directories(servotraj_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
find_package(Threads REQUIRED)  # mintime: the certificate beside the planner's steps
target_link_libraries(servotraj_core PUBLIC Eigen3::Eigen servotraj::kdl Threads::Threads)
target_compile_options(servotraj_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

if(SERVOTRAJ_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  if(NOT pybind11_DIR)
    # Prefer the pybind11 of the Python we build for over Debian's older pybind11-dev.
    execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
      OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _pybind11_rc)
    if(_pybind11_rc EQUAL 0)
      set(pybind11_DIR "${_pybind11_dir}")
    endif()
  endif()
  find_package(pybind11 2.10 CONFIG REQUIRED)
  file(GLOB SERVOTRAJ_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core ${SERVOTRAJ_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE servotraj_core)
  target_compile_definitions(_core PRIVATE SERVOTRAJ_VERSION="${PROJECT_VERSION}")
  if(SKBUILD)
    install(TARGETS _core LIBRARY DESTINATION servotraj)
  else()
    # A plain CMake build drops the module beside the sources, for tests run from the tree.
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/servotraj)
  endif()
endif()

if(SERVOTRAJ_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  file(GLOB SERVOTRAJ_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  add_executable(servotraj_tests ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/main.cpp ${SERVOTRAJ_TEST_SOURCES})
  target_link_libraries(servotraj_tests PRIVATE servotraj_core doctest::doctest)
  # One CTest entry per test file, so the report mirrors the modules.
  foreach(_src ${SERVOTRAJ_TEST_SOURCES})
    get_filename_component(_name ${_src} NAME_WE)
    add_test(NAME ${_name} COMMAND servotraj_tests --source-file=*${_name}.cpp --no-intro)
  endforeach()
endif()

if(SERVOTRAJ_BENCH)
  file(GLOB SERVOTRAJ_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/cpp/*.cpp)
  foreach(_src ${SERVOTRAJ_BENCH_SOURCES})
    get_filename_component(_name ${_src} NAME_WE)
    add_executable(${_name} ${_src})
    target_link_libraries(${_name} PRIVATE servotraj_core)
  endforeach()
endif()
