# Run at every build (apps/CMakeLists.txt, target geosph_git_revision): writes OUT, a source file
# defining geosph::app::build_info::git_revision: the environment's GEOSPH_GIT_REVISION when set
# (the GPU machine's copy of the tree: its git metadata there named the commit the copy was based
# on, befc244-dirty, for a tree of f70e9ab), else `git describe --always --dirty` of SRC, else
# "unknown". The file is replaced only when the revision changed, so an unchanged tree relinks
# nothing. A configure-time revision went stale: runs of later commits recorded it.
if(DEFINED ENV{GEOSPH_GIT_REVISION} AND NOT "$ENV{GEOSPH_GIT_REVISION}" STREQUAL "")
  set(rev "$ENV{GEOSPH_GIT_REVISION}")
else()
  execute_process(COMMAND git describe --always --dirty --abbrev=10
                  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE rev
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT rev)
  set(rev "unknown")
endif()
file(WRITE ${OUT}.tmp "// Generated at build time by cmake/git_revision.cmake.\n#include \"build_info.hpp\"\n\nnamespace geosph::app::build_info {\nconst char* const git_revision = \"${rev}\";\n}  // namespace geosph::app::build_info\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
file(REMOVE ${OUT}.tmp)
