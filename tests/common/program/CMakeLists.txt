# The program language: every instruction and every error names file:line.
vigil_add_test(NAME test_program LABEL unit SOURCES test_program.cpp LIBS vigil::program)
# Program and pendant templates: expressions, loops, their limits.
vigil_add_test(NAME test_template LABEL unit SOURCES test_template.cpp LIBS vigil::program)
