fw_test(unit_giru LABEL unit
        SOURCES test_giru_kinematics.cpp test_giru_dynamics.cpp test_giru_cube.cpp test_giru_ctc.cpp
                test_giru_braking.cpp
        LIBS fw_giru eigen)

# Heap guard: the controller (and the plant it runs against) never allocate.
if(NOT FW_SANITIZE)
  fw_test(unit_giru_alloc LABEL unit SOURCES test_giru_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
          LIBS fw_giru sim_giru_plant)
endif()
