# Fault injection on the whole ERM in lockstep (label `faults`): master reboot with a drive in
# Fault, the e-stop chain opened at each node mid-move, a rogue controlword, the drives'
# safety objects over SDO.  tools/check runs them with every label of the host build and
# under ASan/UBSan (host-asan preset).
fw_test(sim_erm_faults LABEL faults TIMEOUT 900
        SOURCES test_erm_faults.cpp
        LIBS sim_erm_system)
