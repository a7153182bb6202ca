vigil_add_subdirectories(core protocol kinematics cell geometry motion config params wire)
