# firmware/: everything that decides.  Depends on hal/ and Eigen only; never on a board or OS header.
add_subdirectory(core)
add_subdirectory(joint)
foreach(module erm canopen giru pa10 apps)
  add_subdirectory(${module})
endforeach()
