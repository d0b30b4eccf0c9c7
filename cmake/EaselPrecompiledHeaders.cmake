# Precompiled headers for the heavy third-party libraries (docs/development.md).
#
# Parsing OpenCV, Eigen, nlohmann-json, GoogleTest/GoogleMock and Beast/Asio costs 2-4 s per header
# set in every translation unit that includes them; a .gch loads in about a second. The header
# sets, each built once per preset and reused (REUSE_FROM) by every target of its kind:
#   easel_pch_core    OpenCV core/imgproc, Eigen, nlohmann-json and the standard library: libraries,
#                     tools, benchmarks
#   easel_pch_tests   the core set plus GoogleTest and GoogleMock: every test executable
#   easel_pch_server  the core set plus Beast and Asio (with the server's Asio/Beast macros): the
#                     server, the server benchmark and the HTTP fuzz replay; easel_pch_server_tests
#                     adds GoogleTest for the server's tests
#   easel_pch_cli     the core set plus CLI11: the `easel` binary and the command-line tools
# A reusing target must compile with the same options as the set's own target (GCC refuses a .gch
# built otherwise; -Winvalid-pch with -Werror makes that an error, never a silent slow path), so the
# sets link the same warning and sanitizer targets as every module. Sources never rely on the
# precompiled set: each still includes what it uses, so EASEL_PCH=OFF builds the same code.
option(EASEL_PCH "Precompile the heavy third-party headers" ON)

set(EASEL_PCH_STD_HEADERS
    <algorithm> <array> <atomic> <chrono> <cmath> <cstddef> <cstdint> <cstring> <filesystem>
    <fstream> <functional> <map> <memory> <mutex> <optional> <set> <sstream> <string> <string_view>
    <thread> <unordered_map> <utility> <variant> <vector>)
set(EASEL_PCH_CORE_HEADERS ${EASEL_PCH_STD_HEADERS} <opencv2/core.hpp> <opencv2/imgproc.hpp>
                           <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry>)

function(easel_pch_set name)
  cmake_parse_arguments(P "" "" "HEADERS;LIBS;DEFINES;OPTIONS" ${ARGN})
  set(stub "${PROJECT_BINARY_DIR}/pch/${name}.cpp")
  if(NOT EXISTS "${stub}")
    file(WRITE "${stub}" "// Compiles the precompiled header set ${name} (cmake/EaselPrecompiledHeaders.cmake).\n")
  endif()
  add_library(${name} OBJECT "${stub}")
  target_link_libraries(${name} PRIVATE ${P_LIBS} easel_warnings easel_sanitizers)
  target_compile_definitions(${name} PRIVATE ${P_DEFINES})
  target_compile_options(${name} PRIVATE ${P_OPTIONS})
  target_precompile_headers(${name} PRIVATE ${P_HEADERS})
  if(EASEL_PCH_COMPILER_LAUNCHER)
    set_target_properties(${name} PROPERTIES CXX_COMPILER_LAUNCHER "${EASEL_PCH_COMPILER_LAUNCHER}")
  endif()
endfunction()

if(EASEL_PCH)
  set(easel_pch_core_libs ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json)
  easel_pch_set(easel_pch_core HEADERS ${EASEL_PCH_CORE_HEADERS} LIBS ${easel_pch_core_libs})
  if(EASEL_BUILD_TESTS)
    easel_pch_set(easel_pch_tests HEADERS ${EASEL_PCH_CORE_HEADERS} <gtest/gtest.h> <gmock/gmock.h>
                  LIBS ${easel_pch_core_libs} GTest::gtest GTest::gmock
                  OPTIONS ${EASEL_GLUE_COMPILE_OPTIONS})
  endif()
  easel_pch_set(easel_pch_server
                HEADERS ${EASEL_PCH_CORE_HEADERS} <boost/asio.hpp> <boost/beast/core.hpp>
                        <boost/beast/http.hpp> <boost/beast/websocket.hpp>
                LIBS ${easel_pch_core_libs} Boost::headers
                DEFINES BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
  easel_pch_set(easel_pch_cli HEADERS ${EASEL_PCH_CORE_HEADERS} <CLI/CLI.hpp>
                LIBS ${easel_pch_core_libs} CLI11::CLI11 OPTIONS ${EASEL_GLUE_COMPILE_OPTIONS})
  if(EASEL_BUILD_TESTS)
    easel_pch_set(easel_pch_server_tests
                  HEADERS ${EASEL_PCH_CORE_HEADERS} <boost/asio.hpp> <boost/beast/core.hpp>
                          <boost/beast/http.hpp> <boost/beast/websocket.hpp> <gtest/gtest.h>
                          <gmock/gmock.h>
                  LIBS ${easel_pch_core_libs} Boost::headers GTest::gtest GTest::gmock
                  DEFINES BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
  endif()
endif()

# easel_use_pch(<target> <set>): <target> compiles with the precompiled header set easel_pch_<set>.
# The cli set is for glue code: its users compile at EASEL_GLUE_COMPILE_OPTIONS, as the set does.
function(easel_use_pch target set)
  if(set STREQUAL "cli")
    target_compile_options(${target} PRIVATE ${EASEL_GLUE_COMPILE_OPTIONS})
  endif()
  if(EASEL_PCH AND TARGET easel_pch_${set})
    target_precompile_headers(${target} REUSE_FROM easel_pch_${set})
  endif()
endfunction()
