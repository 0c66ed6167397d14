# Real-data support: the converter scripts/fetch-data runs, and the tests over its output.
add_executable(mvtf_import_real import_real.cpp)
target_link_libraries(mvtf_import_real PRIVATE mvtf)

mvtf_test(integration_tests real_data_test.cpp)
mvtf_test(guideme_integration_tests guideme_test.cpp)
add_dependencies(guideme_integration_tests mvtf_cli)  # runs `mvtf` end to end
mvtf_test(sampling_integration_tests sampling_test.cpp)
mvtf_test(sample_tf_cli_tests sample_tf_cli_test.cpp)
add_dependencies(sample_tf_cli_tests mvtf_cli)  # runs `mvtf synth` and `mvtf sample-tf`
mvtf_test(cli_args_tests cli_args_test.cpp)
add_dependencies(cli_args_tests mvtf_cli)  # runs `mvtf synth`, `mvtf store build` and `mvtf render`
mvtf_test(render_store_integration_tests render_store_test.cpp)
add_dependencies(render_store_integration_tests mvtf_cli)  # runs `mvtf store build` and `mvtf render`
mvtf_test(derive_cli_tests derive_cli_test.cpp)
add_dependencies(derive_cli_tests mvtf_cli)  # runs `mvtf derive`
mvtf_test(convert_cli_tests convert_cli_test.cpp)
add_dependencies(convert_cli_tests mvtf_cli)  # runs `mvtf synth` and `mvtf convert`
