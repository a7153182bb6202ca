vigil_add_test(NAME test_core LABEL unit SOURCES test_parse_number.cpp LIBS vigil::core)
