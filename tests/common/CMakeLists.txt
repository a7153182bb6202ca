vigil_add_subdirectories(core kinematics cell geometry motion config params wire)
