# The layering check: every #include of a library folder must name a header of itself, of a folder it
# may include, of a library it may use, or of the C++ / C standard library or POSIX. What each folder
# may include is written once, in README.md's Layout section, in the fenced block opened by ```layering;
# this script reads it from there, so README and check cannot drift. tests/ and bench/ are not checked.
#
#   cmake [-DROOT=<tree>] [-DREADME=<file>] -P tests/layering/check_layering.cmake
#
# ROOT defaults to the tree holding this script, README to ROOT/README.md. Prints `FILE:LINE: ...` for
# each forbidden include, and fails when there is any.
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED ROOT)
  get_filename_component(ROOT "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
endif()
if(NOT DEFINED README)
  set(README "${ROOT}/README.md")
endif()

# external headers by library: the name used in README's matrix, then regexes on the header name
set(_libraries eigen yaml-cpp png graphicsmagick urdfdom assimp nlohmann glpk boost mujoco gl glfw httplib openssl sqlite3 cli11
    catch2 benchmark)
set(_lib_eigen "^Eigen/" "^unsupported/Eigen/")
set(_lib_yaml-cpp "^yaml-cpp/")
set(_lib_png "^png\\.h$" "^pngconf\\.h$")
set(_lib_graphicsmagick "^magick/")
# console_bridge is urdfdom's logger (its errors arrive through it)
set(_lib_urdfdom "^urdf_[a-z_]+/" "^urdf_[a-z_]+\\.h$" "^console_bridge/")
set(_lib_assimp "^assimp/")
set(_lib_nlohmann "^nlohmann/")
set(_lib_glpk "^glpk\\.h$")
set(_lib_boost "^boost/")
set(_lib_mujoco "^mujoco/" "^mujoco\\.h$")
set(_lib_gl "^GL/")
set(_lib_glfw "^GLFW/")
set(_lib_httplib "^httplib\\.h$")
set(_lib_openssl "^openssl/")
set(_lib_sqlite3 "^sqlite3\\.h$")
set(_lib_cli11 "^CLI/")
set(_lib_catch2 "^catch2/")
set(_lib_benchmark "^benchmark/")

# what the matrix may never allow, whatever README says (STYLE.md's layering)
set(_never_planner_libs mujoco gl glfw httplib openssl sqlite3)
set(_never_learning_libs mujoco gl glfw httplib openssl sqlite3)
set(_never_sim_folders planner learning)

# the C++ standard library (C++23), the C library, and POSIX; anything else in <> must be classified above
set(_std_headers
  algorithm any array atomic barrier bit bitset cassert ccomplex cctype cerrno cfenv cfloat charconv chrono
  cinttypes ciso646 climits clocale cmath codecvt compare complex concepts condition_variable coroutine
  csetjmp csignal cstdalign cstdarg cstdbool cstddef cstdint cstdio cstdlib cstring ctgmath ctime cuchar
  cwchar cwctype deque exception execution expected filesystem format forward_list fstream functional future
  generator initializer_list iomanip ios iosfwd iostream istream iterator latch limits list locale map
  mdspan memory memory_resource mutex new numbers numeric optional ostream print queue random ranges ratio
  regex scoped_allocator semaphore set shared_mutex source_location span spanstream sstream stack
  stacktrace stdexcept stdfloat stop_token streambuf string string_view strstream syncstream system_error
  thread tuple type_traits typeindex typeinfo unordered_map unordered_set utility valarray variant vector
  version
  assert.h complex.h ctype.h errno.h fenv.h float.h inttypes.h iso646.h limits.h locale.h math.h setjmp.h
  signal.h stdalign.h stdarg.h stdatomic.h stdbool.h stddef.h stdint.h stdio.h stdlib.h stdnoreturn.h
  string.h tgmath.h threads.h time.h uchar.h wchar.h wctype.h
  aio.h arpa/inet.h cpio.h dirent.h dlfcn.h fcntl.h fmtmsg.h fnmatch.h ftw.h glob.h grp.h iconv.h
  langinfo.h libgen.h monetary.h mqueue.h ndbm.h net/if.h netdb.h netinet/in.h netinet/tcp.h nl_types.h
  poll.h pthread.h pwd.h regex.h sched.h search.h semaphore.h spawn.h strings.h sys/ipc.h sys/mman.h
  sys/msg.h sys/resource.h sys/select.h sys/sem.h sys/shm.h sys/socket.h sys/stat.h sys/statvfs.h
  sys/time.h sys/times.h sys/types.h sys/uio.h sys/un.h sys/utsname.h sys/wait.h syslog.h tar.h termios.h
  ulimit.h unistd.h utime.h utmpx.h wordexp.h)

# folders never checked, beside hidden ones and build folders
set(_unchecked_folders tests bench scripts cmake node_modules out Testing)
set(_source_globs *.h *.hh *.hpp *.hxx *.inl *.ipp *.c *.cc *.cpp *.cxx)

# _layering_library(<header> <out>): the library of an external header, or "" when unknown
function(_layering_library header out)
  foreach(lib IN LISTS _libraries)
    foreach(re IN LISTS _lib_${lib})
      if(header MATCHES "${re}")
        set(${out} "${lib}" PARENT_SCOPE)
        return()
      endif()
    endforeach()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

# _layering_violation(<text>...): records one violation, its pieces joined
function(_layering_violation)
  string(CONCAT v ${ARGN})
  list(APPEND _violations "${v}")
  set(_violations "${_violations}" PARENT_SCOPE)
endfunction()

# read the matrix from README
if(NOT EXISTS "${README}")
  message(FATAL_ERROR "layering: ${README} does not exist; the dependency matrix is read from README.md's "
    "Layout section (pass -DREADME=<file> to check against another)")
endif()
# lines of README, with what CMake lists treat specially hidden (the block itself uses none of it)
file(READ "${README}" _readme_text)
string(REPLACE "\r" "" _readme_text "${_readme_text}")
string(REPLACE "\\" "/" _readme_text "${_readme_text}")
string(REPLACE ";" "," _readme_text "${_readme_text}")
string(REPLACE "[" "(" _readme_text "${_readme_text}")
string(REPLACE "]" ")" _readme_text "${_readme_text}")
string(REPLACE "\n" ";" _readme_lines "${_readme_text}")
set(_in_block FALSE)
set(_block_found FALSE)
set(_block_closed FALSE)
set(_folders "")
set(_readme_line 0)
foreach(line IN LISTS _readme_lines)
  math(EXPR _readme_line "${_readme_line} + 1")
  if(NOT _in_block)
    if(line MATCHES "^```layering[ \t]*$")
      set(_in_block TRUE)
      set(_block_found TRUE)
    endif()
    continue()
  endif()
  if(line MATCHES "^```")
    set(_block_closed TRUE)
    break()
  endif()
  # comments and blank lines
  if(line MATCHES "^[ \t]*(#.*)?$")
    continue()
  endif()
  # folder: folders | libraries
  if(NOT line MATCHES "^[ \t]*([a-z_]+):([^|]*)\\|(.*)$")
    message(FATAL_ERROR "layering: ${README}:${_readme_line}: '${line}' is not a matrix row; write "
      "'FOLDER: FOLDERS IT MAY INCLUDE | LIBRARIES IT MAY INCLUDE' (names separated by spaces, * for all)")
  endif()
  set(folder "${CMAKE_MATCH_1}")
  set(deps "${CMAKE_MATCH_2}")
  set(libs "${CMAKE_MATCH_3}")
  string(REGEX REPLACE "[ \t,]+" ";" deps "${deps}")
  string(REGEX REPLACE "[ \t,]+" ";" libs "${libs}")
  list(REMOVE_ITEM deps "")
  list(REMOVE_ITEM libs "")
  if(folder IN_LIST _folders)
    message(FATAL_ERROR "layering: ${README}:${_readme_line}: folder '${folder}' has a second row")
  endif()
  list(APPEND _folders "${folder}")
  set(_deps_${folder} "${deps}")
  set(_libs_${folder} "${libs}")
  set(_row_${folder} "${_readme_line}")
endforeach()
if(NOT _block_found)
  message(FATAL_ERROR "layering: ${README} has no dependency matrix: the Layout section must hold a fenced "
    "block opened by a line '```layering' with one row 'FOLDER: FOLDERS | LIBRARIES' per library folder; "
    "restore it (see git log -p README.md)")
endif()
if(NOT _block_closed)
  message(FATAL_ERROR "layering: ${README}: the ```layering block is not closed by a line '```'")
endif()
if(NOT _folders)
  message(FATAL_ERROR "layering: ${README}: the ```layering block has no rows")
endif()

# check the matrix itself: known names, and none of what STYLE.md forbids
foreach(folder IN LISTS _folders)
  set(where "${README}:${_row_${folder}}")
  foreach(dep IN LISTS _deps_${folder})
    if(NOT dep STREQUAL "*" AND NOT dep IN_LIST _folders)
      message(FATAL_ERROR "layering: ${where}: ${folder} may include '${dep}', which has no row of its own; "
        "use one of: ${_folders} (or * for all)")
    endif()
  endforeach()
  foreach(lib IN LISTS _libs_${folder})
    if(NOT lib STREQUAL "*" AND NOT lib IN_LIST _libraries)
      list(JOIN _libraries " " known)
      message(FATAL_ERROR "layering: ${where}: '${lib}' is no library this check knows (${known}); add its "
        "headers to the classification in tests/layering/check_layering.cmake, or fix the name")
    endif()
  endforeach()
  list(JOIN _never_${folder}_libs " " never_libs)
  list(JOIN _never_${folder}_folders " " never_folders)
  foreach(lib IN LISTS _never_${folder}_libs)
    if(lib IN_LIST _libs_${folder} OR "*" IN_LIST _libs_${folder})
      message(FATAL_ERROR "layering: ${where}: the matrix lets ${folder}/ include ${lib}, which STYLE.md "
        "forbids (${folder}/ never includes ${never_libs}); remove it from the row")
    endif()
  endforeach()
  foreach(dep IN LISTS _never_${folder}_folders)
    if(dep IN_LIST _deps_${folder} OR "*" IN_LIST _deps_${folder})
      message(FATAL_ERROR "layering: ${where}: the matrix lets ${folder}/ include ${dep}/, which STYLE.md "
        "forbids (${folder}/ never includes ${never_folders}); remove it from the row")
    endif()
  endforeach()
endforeach()

set(_violations "")
set(_files_checked 0)

# every folder with C++ sources needs a row
file(GLOB _top RELATIVE "${ROOT}" "${ROOT}/*")
foreach(dir IN LISTS _top)
  if(NOT IS_DIRECTORY "${ROOT}/${dir}" OR dir MATCHES "^\\." OR dir IN_LIST _unchecked_folders
     OR dir IN_LIST _folders OR EXISTS "${ROOT}/${dir}/CMakeCache.txt")
    continue()
  endif()
  set(globs "")
  foreach(g IN LISTS _source_globs)
    list(APPEND globs "${ROOT}/${dir}/${g}")
  endforeach()
  file(GLOB_RECURSE sources ${globs})
  if(sources)
    _layering_violation("${dir}/: holds C++ sources but has no row in the matrix of ${README}: add a row "
      "'${dir}: FOLDERS | LIBRARIES'")
  endif()
endforeach()

# check every include of every library folder
foreach(folder IN LISTS _folders)
  if(NOT IS_DIRECTORY "${ROOT}/${folder}")
    continue()
  endif()
  set(deps "${_deps_${folder}}")
  set(libs "${_libs_${folder}}")
  list(JOIN deps " " deps_text)
  list(JOIN libs " " libs_text)
  set(allows "the matrix in README.md allows ${folder}: ${deps_text} | ${libs_text}")
  set(globs "")
  foreach(g IN LISTS _source_globs)
    list(APPEND globs "${ROOT}/${folder}/${g}")
  endforeach()
  file(GLOB_RECURSE sources RELATIVE "${ROOT}" ${globs})
  list(SORT sources)
  foreach(source IN LISTS sources)
    math(EXPR _files_checked "${_files_checked} + 1")
    # split into lines, keeping empty ones and hiding what CMake lists treat specially
    file(READ "${ROOT}/${source}" text)
    string(REPLACE "\r" "" text "${text}")
    string(REPLACE "\\" "/" text "${text}")
    string(REPLACE ";" "," text "${text}")
    string(REPLACE "[" "(" text "${text}")
    string(REPLACE "]" ")" text "${text}")
    string(REPLACE "\n" ";" lines "${text}")
    set(n 0)
    foreach(line IN LISTS lines)
      math(EXPR n "${n} + 1")
      if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]+)[>\"]")
        continue()
      endif()
      set(quoted "${CMAKE_MATCH_1}")
      set(header "${CMAKE_MATCH_2}")
      if(quoted STREQUAL "\"")
        set(shown "\"${header}\"")
      else()
        set(shown "<${header}>")
      endif()
      set(at "${source}:${n}: includes ${shown}")
      # a header of a project folder: itself, or one it may include
      string(REGEX MATCH "^[^/]+" first "${header}")
      if(header MATCHES "/" AND first IN_LIST _folders)
        if(NOT first STREQUAL folder AND NOT first IN_LIST deps AND NOT "*" IN_LIST deps)
          _layering_violation("${at} (folder ${first}/), which ${folder}/ may not include (${allows})")
        endif()
        continue()
      endif()
      # the standard library and POSIX
      if(quoted STREQUAL "<" AND header IN_LIST _std_headers)
        continue()
      endif()
      # an external library
      _layering_library("${header}" lib)
      if(lib)
        if(NOT lib IN_LIST libs AND NOT "*" IN_LIST libs)
          _layering_violation("${at} (${lib}), which ${folder}/ may not include (${allows})")
        endif()
        continue()
      endif()
      # a header of a folder that is no library (tests/, bench/, ...)
      if(header MATCHES "/" AND IS_DIRECTORY "${ROOT}/${first}")
        _layering_violation("${at} (folder ${first}/), which is no library folder of the matrix: a library "
          "never includes it")
        continue()
      endif()
      # anything else
      if(quoted STREQUAL "\"")
        _layering_violation("${at}, which is no header of a library folder written from the project root "
          "(e.g. \"worlds/world.h\") nor of a known library: write it from the root, or classify its library "
          "in tests/layering/check_layering.cmake and add it to README.md's matrix")
      else()
        _layering_violation("${at}, a header of no library this check knows (nor standard C++, C or "
          "POSIX): classify its library in tests/layering/check_layering.cmake and allow it in README.md's "
          "matrix for ${folder}/ if it belongs there")
      endif()
    endforeach()
  endforeach()
endforeach()

# report
list(LENGTH _violations count)
if(count GREATER 0)
  foreach(v IN LISTS _violations)
    message("${v}")
  endforeach()
  message(FATAL_ERROR "layering: ${count} violation(s) of the matrix of ${README} (in ${ROOT})")
endif()
list(LENGTH _folders folder_count)
message("layering: ${_files_checked} files in ${folder_count} folders follow the matrix of ${README}")
