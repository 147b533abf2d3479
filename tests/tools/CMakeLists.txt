# Tests of the tool's libraries that are not engine material (the authors' checkpoint importer).
# test_authors_import reads ../shared/data/authors_sngnn2d (FORMAT.md there) and skips without it.
sngnn2d_add_test(test_authors_import SOURCES test_authors_import.cpp
  LIBS sngnn2d_authors_import sngnn2d::engine PROPERTIES LABELS data)
target_compile_definitions(test_authors_import PRIVATE
  SNGNN2D_AUTHORS_DIR="${PROJECT_SOURCE_DIR}/../shared/data/authors_sngnn2d")
