# Runs the shell blocks of a README that carry a "<!-- test: TAG -->" line just before their
# opening fence, verbatim, with OUT set: the commands a user copies are the ones that are tested.
#
#   cmake -DREADME=<file> -DTAGS=<tag;tag> -DOUT=<folder> -DWORKDIR=<folder>
#         [-DTOOL_DIRS=<folder;...>] [-DFRESH=ON] [-DEXPECT=<file;...>] -P run_readme_command.cmake
#
# TOOL_DIRS are put first on PATH (the idlc and cc CMake found); FRESH empties OUT first; EXPECT
# lists files (relative to OUT) that must exist and be non-empty afterwards. Any failure is fatal
# and names the README, the tag and the file.
foreach(var README TAGS OUT WORKDIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_readme_command: -D${var}= is required")
  endif()
endforeach()
find_program(SH sh REQUIRED)
file(READ ${README} content)
if(FRESH)
  file(REMOVE_RECURSE ${OUT})
endif()
set(path "$ENV{PATH}")
foreach(dir IN LISTS TOOL_DIRS)
  set(path "${dir}:${path}")
endforeach()

foreach(tag IN LISTS TAGS)
  set(marker "<!-- test: ${tag} -->\n")
  string(FIND "${content}" "${marker}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${README}: no line '<!-- test: ${tag} -->'")
  endif()
  string(LENGTH "${marker}" length)
  math(EXPR at "${at} + ${length}")
  string(SUBSTRING "${content}" ${at} -1 rest)
  string(FIND "${rest}" "\n" eol)
  string(SUBSTRING "${rest}" 0 ${eol} fence)
  if(NOT fence MATCHES "^```")
    message(FATAL_ERROR "${README}: the line after '<!-- test: ${tag} -->' must open a fenced "
                        "block, it is: ${fence}")
  endif()
  math(EXPR eol "${eol} + 1")
  string(SUBSTRING "${rest}" ${eol} -1 rest)
  string(FIND "${rest}" "```" close)
  if(close LESS 1)
    message(FATAL_ERROR "${README}: the block after '<!-- test: ${tag} -->' is empty or not closed")
  endif()
  string(SUBSTRING "${rest}" 0 ${close} block)
  message(STATUS "README block '${tag}' (OUT=${OUT}):\n${block}")
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env "OUT=${OUT}" "PATH=${path}" ${SH} -e -c "${block}"
    WORKING_DIRECTORY ${WORKDIR}
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${README}: block '${tag}' failed (exit ${rc})")
  endif()
endforeach()

foreach(file IN LISTS EXPECT)
  if(NOT EXISTS ${OUT}/${file})
    message(FATAL_ERROR "${README}: blocks '${TAGS}' did not write ${OUT}/${file}")
  endif()
  file(SIZE ${OUT}/${file} size)
  if(size EQUAL 0)
    message(FATAL_ERROR "${README}: blocks '${TAGS}' wrote an empty ${OUT}/${file}")
  endif()
endforeach()
