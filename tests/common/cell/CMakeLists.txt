vigil_add_test(NAME test_cell LABEL unit SOURCES test_cell.cpp LIBS vigil::cell fcl)
