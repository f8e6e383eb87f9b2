# Run at every build (cmake -P, from experiments/CMakeLists.txt): writes OUT,
# a header defining DUET_GIT_COMMIT, and rewrites it only when the value
# changes.  So results headers name the commit that was built, not the one
# CMake last configured.  Uncommitted changes to tracked files add "-dirty-"
# and 12 hex digits of the SHA-1 of `git diff HEAD`: two different edits never
# share a name.  Outside a git checkout the commit is "unknown".
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY "${SOURCE}"
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
else()
  execute_process(COMMAND git diff HEAD --binary WORKING_DIRECTORY "${SOURCE}"
                  OUTPUT_VARIABLE diff ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND NOT diff STREQUAL "")
    string(SHA1 digest "${diff}")
    string(SUBSTRING "${digest}" 0 12 digest)
    set(commit "${commit}-dirty-${digest}")
  endif()
endif()
set(text "// Generated at build time by cmake/duet_commit.cmake; do not edit.\n#pragma once\n#define DUET_GIT_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
