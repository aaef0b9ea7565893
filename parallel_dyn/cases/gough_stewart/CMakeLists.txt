# The Gough-Stewart book model (18 book coordinates) and the extended CTC's compiled law (ectc_native.py).
parallel_dyn_add_extension(_gough_stewart DESTINATION parallel_dyn/cases/gough_stewart
  TOGETHER book_model.cpp ${PARALLEL_DYN_NATIVE_DIR}/joint_inertia.cpp)
