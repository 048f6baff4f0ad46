# coupler_app, in process: the coupling schemes against fakes of the services, the links'
# translation of the scene and the answers, the recorder's files.
find_package(nlohmann_json 3.10 REQUIRED)
cgc_add_gtest(test_coupler_app
  SOURCES test_schemes.cpp test_link_messages.cpp test_recorder.cpp test_guards.cpp
  LIBS coupler_app nlohmann_json::nlohmann_json
  LABELS coupler unit)
