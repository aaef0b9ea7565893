# The core module, generic parts only (any robot), and the closed-chain plant step in a module of its own
# (the opt-in reference plant, loaded only by a run on it). Declared in this folder, not at the top, so
# their objects live in build/.../parallel_dyn/native/: scikit-build-core clears the top CMakeFiles/
# when the isolated build environment changes, and `pip install -e .` again would recompile everything.
# The longest sources first: the build runs them side by side, the short ones (one unity source) after.
parallel_dyn_add_extension(_closed_chain DESTINATION parallel_dyn/native SOURCES closed_chain_plant.cpp)
parallel_dyn_add_extension(_native DESTINATION parallel_dyn/native
  SOURCES generic_plant.cpp ups_plant.cpp translating_plant.cpp
  TOGETHER module.cpp simulation_loop.cpp laws.cpp joint_inertia.cpp)
