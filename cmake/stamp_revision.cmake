# Build-time stamp of the git revision (run by the usp_revision_stamp target
# on every build, not at configure time): writes OUT (a small C++ source
# defining usp::git_revision()) only when the revision or the dirty flag
# changed, so an unchanged tree rebuilds nothing and a new commit recompiles
# one file and relinks.
# Usage: cmake -DSOURCE_DIR=... -DOUT=.../git_revision.cc -P stamp_revision.cmake
set(revision unknown)
find_program(GIT git)
if(GIT)
  execute_process(COMMAND ${GIT} rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0 AND head)
    set(revision ${head})
    # Dirty: tracked files differ from HEAD (staged or not); untracked
    # files (build folders, run outputs) do not count.
    execute_process(COMMAND ${GIT} status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
      OUTPUT_VARIABLE changes RESULT_VARIABLE rc ERROR_QUIET)
    if(NOT rc EQUAL 0)
      set(revision "${revision}-unknown-state")
    elseif(changes)
      set(revision "${revision}-dirty")
    endif()
  endif()
endif()
set(text "// Generated at build time by cmake/stamp_revision.cmake: do not edit.
#include \"common/build_revision.h\"

const char *usp::git_revision()
{
  return \"${revision}\";
}
")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
  message(STATUS "usp: git revision ${revision}")
endif()
