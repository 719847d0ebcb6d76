add_subdirectory(joint)
foreach(module erm erm_plant pa10 giru faults)
  add_subdirectory(${module})
endforeach()
