vigil_add_test(NAME test_cell LABEL unit SOURCES test_cell.cpp LIBS vigil::cell fcl)
# The committed meshes must be what vigil-cellgen writes.
add_dependencies(test_cell vigil-cellgen)
target_compile_definitions(test_cell PRIVATE VIGIL_CELLGEN="$<TARGET_FILE:vigil-cellgen>")
vigil_add_test(NAME test_fingerprint LABEL unit SOURCES test_fingerprint.cpp LIBS vigil::cell)
