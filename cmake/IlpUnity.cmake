# ilp_unity_by_folder(<target>...): with ILP_UNITY_BUILD on, compiles each target's C++ sources
# as unity builds, one translation unit per source folder, or per named unit of folders
# (ilp_unity_unit below), split into chunks of at most ILP_UNITY_MAX_FILES files.
# scripts/test.sh and scripts/sanitize.sh turn it on; it stays off by default because an edit
# then recompiles the file's whole group.
#
# Why: much of a file's compile time is the headers (standard library, Eigen, nlohmann/json,
# doctest, Boost.Program_options): parsing them, then instantiating and optimising the same
# templates again in every file. A unity TU does that once per group. Measured on the test
# command (2 cores, GCC 12): the figures are in README.md, under the quick start.
# Precompiled headers do not pay on top of this, so there are none: on the unit tests' second
# group a PCH of doctest, nlohmann/json, Eigen and the common standard headers left the compile
# at 14.4 s CPU (14.2 s without) and itself took 6.5 s to build, once per target.
#
# Why by folder rather than CMake's default fixed-size batches over the whole target: a file
# only ever shares a TU with files of its own folder, so
#  - a name clash (two anonymous-namespace or static helpers of the same name, or a file-scope
#    `using namespace` that makes a call ambiguous) can only involve files of one folder, which
#    usually share one author and one helper header, and
#  - adding a file elsewhere never moves a file into a new group. (Fixed-size batches follow the
#    alphabetical order of the whole target, so one new file reshuffles every later batch and can
#    expose a clash between two files nobody touched.)
# Named units (ilp_unity_unit) keep both properties for the folders they list: the list is fixed
# in CMakeLists.txt, so a file shares a TU only with the files of its unit's folders. The library
# has three (CMakeLists.txt): its nine JSON-reading and -writing files cost 43.15 s CPU at -O3 as
# one TU against 63.36 s as their five folder TUs (same load, GCC 12); the whole library at -O3
# 149.3 and 158.4 CPU s against 191.8 and 210.6 in folder units (clean builds, alternating), the
# sanitizer build 207.1 against 248.9 (README.md has the test command's figures). Larger units
# cost memory (1.25 GB for the solver's at -O3) and wall time (a unit compiles on one core), so
# a unit holds at most ILP_UNITY_MAX_FILES files.
#
# A clash is a compile error in .../Unity/unity_<folder>_<n>_cxx.cxx naming both files. Fix it by
# giving the helper a unique name (or moving the shared helper into a header); as a last resort
# mark the file set_source_files_properties(<file> PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON) with
# a comment saying why. `cmake -DILP_UNITY_BUILD=ON` reproduces CI's groups locally.
include_guard(GLOBAL)

option(ILP_UNITY_BUILD "Compile each source folder (or named unit of folders) of a target as one unit (unity build), as scripts/test.sh does" OFF)
set(ILP_UNITY_MAX_FILES 48 CACHE STRING "Most source files in one unity translation unit")

# ilp_unity_unit(<unit> <folder>...): the sources of these folders (relative to the project)
# share one unit, named <unit>, in every target that has them, instead of one unit per folder.
# Call it before ilp_unity_by_folder. A file then shares a TU with the files of the unit's
# folders only, and the list is written out here, so adding a file moves no other file between
# units, as with folders alone.
function(ilp_unity_unit unit)
  string(MAKE_C_IDENTIFIER "${unit}" unit_key)
  foreach(folder IN LISTS ARGN)
    string(MAKE_C_IDENTIFIER "${folder}" key)
    get_property(already GLOBAL PROPERTY ILP_UNITY_UNIT_OF_${key})
    if(already AND NOT already STREQUAL unit_key)
      message(FATAL_ERROR "ilp_unity_unit: ${folder} is already in unit ${already}")
    endif()
    set_property(GLOBAL PROPERTY ILP_UNITY_UNIT_OF_${key} "${unit_key}")
  endforeach()
endfunction()

function(ilp_unity_by_folder)
  if(NOT ILP_UNITY_BUILD)
    return()
  endif()
  foreach(target IN LISTS ARGN)
    if(NOT TARGET ${target})
      continue()
    endif()
    get_target_property(sources ${target} SOURCES)
    get_target_property(source_dir ${target} SOURCE_DIR)
    # Folder (relative to the project) -> its sources, in sorted order so that groups are stable.
    set(folders "")
    foreach(src IN LISTS sources)
      if(NOT src MATCHES "\\.(cpp|cc|cxx)$")
        continue()
      endif()
      get_filename_component(abs "${src}" ABSOLUTE BASE_DIR "${source_dir}")
      get_source_file_property(skip "${abs}" TARGET_DIRECTORY ${target} SKIP_UNITY_BUILD_INCLUSION)
      file(RELATIVE_PATH in_build "${PROJECT_BINARY_DIR}" "${abs}")
      if(skip OR NOT in_build MATCHES "^\\.\\./")  # skipped, or generated in the build tree
        continue()
      endif()
      file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${abs}")
      get_filename_component(folder "${rel}" DIRECTORY)
      string(MAKE_C_IDENTIFIER "${folder}" key)
      get_property(unit GLOBAL PROPERTY ILP_UNITY_UNIT_OF_${key})
      if(unit)  # the folder shares a named unit with others (ilp_unity_unit)
        set(key "${unit}")
      endif()
      list(APPEND folders ${key})
      list(APPEND files_${key} "${abs}")
    endforeach()
    list(REMOVE_DUPLICATES folders)
    foreach(key IN LISTS folders)
      list(SORT files_${key})
      list(LENGTH files_${key} n)
      # Even chunks: ceil(n / max) groups, file i into group i * groups / n.
      math(EXPR groups "(${n} + ${ILP_UNITY_MAX_FILES} - 1) / ${ILP_UNITY_MAX_FILES}")
      set(i 0)
      foreach(abs IN LISTS files_${key})
        math(EXPR chunk "${i} * ${groups} / ${n}")
        set_source_files_properties("${abs}" TARGET_DIRECTORY ${target} PROPERTIES UNITY_GROUP "${key}_${chunk}")
        math(EXPR i "${i} + 1")
      endforeach()
      unset(files_${key})
    endforeach()
    # GROUP mode: only sources with a UNITY_GROUP are merged; the rest (generated sources,
    # skipped files) compile on their own.
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  endforeach()
endfunction()
