# The tree's rules, read from the target graph the configure step writes
# (build/vigil-target-graph.txt): docs/architecture.md shows that graph, and product targets
# never link harness targets (docs/architecture.md, "Product and harness").
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_graph ${CMAKE_BINARY_DIR}/vigil-target-graph.txt)
add_test(NAME tree.graph_matches_docs
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_tree.py docs ${_graph}
                 ${PROJECT_SOURCE_DIR}/docs/architecture.md)
add_test(NAME tree.product_never_links_harness
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_tree.py harness ${_graph}
                 ${CMAKE_CURRENT_SOURCE_DIR}/known_harness_links.txt)
set_tests_properties(tree.graph_matches_docs tree.product_never_links_harness
                     PROPERTIES LABELS unit TIMEOUT 60)
# The checker itself, on made-up graphs: each rule fails when broken.
add_test(NAME tree.check_tree_self_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_check_tree.py)
set_tests_properties(tree.check_tree_self_test PROPERTIES LABELS unit TIMEOUT 60)
