# Target tests: images of the mps2-an386 preset run on QEMU (-icount shift=0) from a host
# CppUTest executable that also runs the same experiment natively and compares.  The images
# are built by `cmake --build --preset mps2-an386` (tools/check does it first); a missing
# image is a test failure, not a skip.
set(MPS2_BIN ${PROJECT_SOURCE_DIR}/build/mps2-an386/bin)
add_library(qemu_runner OBJECT qemu_runner.cpp)
target_include_directories(qemu_runner PUBLIC ${PROJECT_SOURCE_DIR})
fw_test(target_joint_pil LABEL target SOURCES test_joint_pil.cpp $<TARGET_OBJECTS:qemu_runner>
        LIBS sim_joint_demo)
target_compile_definitions(target_joint_pil PRIVATE MPS2_BIN="${MPS2_BIN}")
add_subdirectory(erm)
