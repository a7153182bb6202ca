# The tools' text formats: CSV traces, HTML and URL escaping.
vigil_add_test(NAME test_text LABEL unit SOURCES test_text.cpp LIBS vigil::text)
