# The docs hold what the code cites: every `protocols.md §N.M` / `physics.md §N` citation in the tree
# names a heading of docs/protocols.md / docs/physics.md, and every reference document named by its
# bare name is in docs/ (tools/check_doc_refs).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_refs COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_doc_refs ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_refs PROPERTIES LABELS unit TIMEOUT 60)
