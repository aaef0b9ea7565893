// parallel_dyn.native's extension module, built by CMake at pip install (parallel_dyn/native/CMakeLists.txt)
// against the pin wheel's CMake configuration; loaded by parallel_dyn/native/__init__.py.
#include <boost/python.hpp>

namespace parallel_dyn {
void export_plant_stepper();
void export_laws();
void export_translating_plant();
void export_ups_plant();
void export_generic_plant();
}  // namespace parallel_dyn

BOOST_PYTHON_MODULE(_native) {
  parallel_dyn::export_plant_stepper();  // first: the Stepper bases the plants derive from
  parallel_dyn::export_laws();
  parallel_dyn::export_translating_plant();
  parallel_dyn::export_ups_plant();
  parallel_dyn::export_generic_plant();
}
