# The git commit of the source tree, recorded in every results header (DESIGN §2).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE DUET_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE _duet_git_rc)
if(NOT _duet_git_rc EQUAL 0 OR DUET_GIT_COMMIT STREQUAL "")
  set(DUET_GIT_COMMIT "unknown")
endif()
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE _duet_git_dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT _duet_git_dirty STREQUAL "")
  set(DUET_GIT_COMMIT "${DUET_GIT_COMMIT}-dirty")
endif()
