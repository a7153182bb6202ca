vigil_add_test(NAME test_scenario_runner LABEL unit
  SOURCES test_scenario_file.cpp test_verdict.cpp test_plot.cpp test_summary.cpp
          test_process.cpp test_runner_fake.cpp test_summary_html.cpp
  LIBS vigil::scenario nlohmann_json::nlohmann_json)
