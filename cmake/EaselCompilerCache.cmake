# The compiler cache and the linker, chosen once for every preset (docs/development.md).
#
# ccache (installed by scripts/install-deps) compiles through the user's cache folder, outside the
# checkout (ccache's default, ~/.cache/ccache, or CCACHE_DIR), so a second clone in another folder,
# as CI's is, hits what the first one compiled:
#  * CCACHE_BASEDIR = the source tree: the absolute -I and source paths become relative to the build
#    folder, the same in every clone;
#  * CCACHE_NOHASHDIR: the -g builds (the sanitizer preset) do not hash the working folder; the cost
#    is a debug-info compile folder of whichever clone compiled first;
#  * CCACHE_SLOPPINESS: the precompiled headers (cmake/EaselPrecompiledHeaders.cmake) are hashed by
#    content, and a fresh .gch is as good as an old one (ccache's manual, "Precompiled headers");
#  * CCACHE_PCH_EXTSUM: a user of a precompiled header set hashes the set's .gch.sum, a digest of
#    what the .gch was built from (cmake/ccache-pch), not the .gch, whose bytes differ per compile;
#  * CCACHE_MAXSIZE: a release plus a sanitizer build of one commit took ~1 GB compressed; 20 GB
#    keeps several commits of both.
# EASEL_CCACHE=OFF (or a CMAKE_CXX_COMPILER_LAUNCHER of the user's) turns it off.
option(EASEL_CCACHE "Compile through ccache when it is installed" ON)
find_program(EASEL_CCACHE_PROGRAM ccache)
if(EASEL_CCACHE AND EASEL_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(EASEL_CCACHE_ENV
      "${CMAKE_COMMAND}" -E env
      "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}"
      CCACHE_NOHASHDIR=1
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      CCACHE_PCH_EXTSUM=1
      CCACHE_MAXSIZE=20G)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${EASEL_CCACHE_ENV} "${EASEL_CCACHE_PROGRAM}")
  # The precompiled header sets compile through cmake/ccache-pch, which writes their .gch.sum.
  set(EASEL_PCH_COMPILER_LAUNCHER ${EASEL_CCACHE_ENV} sh "${PROJECT_SOURCE_DIR}/cmake/ccache-pch"
      "${EASEL_CCACHE_PROGRAM}")
  message(STATUS "Compiler cache: ${EASEL_CCACHE_PROGRAM} (base ${PROJECT_SOURCE_DIR})")
elseif(NOT EASEL_CCACHE_PROGRAM)
  message(STATUS "Compiler cache: none (scripts/install-deps installs ccache)")
endif()

# mold links the test executables several times faster than GNU ld (docs/development.md); GCC 12
# takes it with -fuse-ld=mold. Without it the default linker is used.
option(EASEL_MOLD "Link with mold when it is installed" ON)
find_program(EASEL_MOLD_PROGRAM mold)
if(EASEL_MOLD AND EASEL_MOLD_PROGRAM AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_link_options(-fuse-ld=mold)
  message(STATUS "Linker: mold (${EASEL_MOLD_PROGRAM})")
endif()
