vigil_add_test(NAME test_protocol LABEL unit SOURCES test_protocol.cpp LIBS vigil::protocol)
