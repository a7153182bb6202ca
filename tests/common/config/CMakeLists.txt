vigil_add_test(NAME test_config LABEL unit SOURCES test_reader.cpp LIBS vigil::config)
