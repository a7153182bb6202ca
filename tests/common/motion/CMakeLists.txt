vigil_add_test(NAME test_motion LABEL unit SOURCES test_motion.cpp LIBS vigil::motion)
