vigil_add_test(NAME test_core LABEL unit SOURCES test_parse_number.cpp test_text_file.cpp test_fixed_fifo.cpp test_data_dir.cpp test_random_clock.cpp
  LIBS vigil::core)
