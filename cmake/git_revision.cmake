# Run at every build (apps/CMakeLists.txt, target geosph_git_revision): writes OUT, a source file
# defining geosph::app::build_info::git_revision from `git describe --always --dirty` of SRC (or
# the environment's GEOSPH_GIT_REVISION in a tree without .git, the GPU machine's; else
# "unknown"). The file is replaced only when the revision changed, so an unchanged tree relinks
# nothing. A configure-time revision went stale: runs of later commits recorded it.
execute_process(COMMAND git describe --always --dirty --abbrev=10
                WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE rev
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rev AND DEFINED ENV{GEOSPH_GIT_REVISION})
  set(rev "$ENV{GEOSPH_GIT_REVISION}")
endif()
if(NOT rev)
  set(rev "unknown")
endif()
file(WRITE ${OUT}.tmp "// Generated at build time by cmake/git_revision.cmake.\n#include \"build_info.hpp\"\n\nnamespace geosph::app::build_info {\nconst char* const git_revision = \"${rev}\";\n}  // namespace geosph::app::build_info\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
file(REMOVE ${OUT}.tmp)
