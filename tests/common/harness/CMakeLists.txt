# The allocation hook counts every form (so that the no-heap tests prove what they say).
vigil_add_test(NAME test_alloc_hook LABEL unit SOURCES test_alloc_hook.cpp LIBS vigil::alloc_hook)
