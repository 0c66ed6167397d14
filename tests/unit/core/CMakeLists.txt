mvtf_test(core_tests volume_test.cpp slice_test.cpp orientation_test.cpp quantize_test.cpp json_limit_test.cpp memory_budget_test.cpp)
