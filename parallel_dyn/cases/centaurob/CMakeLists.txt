# CENTAUROB's compiled leg_ctc law (leg_ctc_native.py).
parallel_dyn_add_extension(_centaurob DESTINATION parallel_dyn/cases/centaurob SOURCES leg_ctc.cpp)
