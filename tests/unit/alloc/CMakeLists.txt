# Heap-use guard: malloc and friends are interposed (glibc allows an executable to define
# them), operator new reaches them through the C++ runtime and CppUTest, so every heap
# allocation in the process is counted while the counter is armed.
add_library(alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
fw_test(unit_alloc LABEL unit SOURCES test_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
        LIBS sim_joint_demo)
