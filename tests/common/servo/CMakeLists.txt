# The servo model: one-cycle lag, critically damped second order.
vigil_add_test(NAME test_servo_model LABEL unit SOURCES test_servo_model.cpp LIBS vigil::servo)
