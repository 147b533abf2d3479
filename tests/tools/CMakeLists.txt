# Tests of the tool's libraries that are not engine material (the authors' checkpoint importer).
# test_authors_import reads ../shared/data/authors_sngnn2d (FORMAT.md there) and skips without it.
sngnn2d_add_test(test_authors_import SOURCES test_authors_import.cpp
  LIBS sngnn2d_authors_import sngnn2d::engine PROPERTIES LABELS data)
target_compile_definitions(test_authors_import PRIVATE
  SNGNN2D_AUTHORS_DIR="${PROJECT_SOURCE_DIR}/../shared/data/authors_sngnn2d")
# The graph comparison reads the pack's deflated .npz with zlib (a test-only dependency).
find_package(ZLIB)
if(ZLIB_FOUND)
  target_link_libraries(test_authors_import PRIVATE ZLIB::ZLIB)
  target_compile_definitions(test_authors_import PRIVATE SNGNN2D_HAVE_ZLIB=1)
endif()
