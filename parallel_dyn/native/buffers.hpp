// Float64 numpy arrays seen from C++ through the buffer protocol (no numpy headers needed).
#pragma once

#include <Python.h>

#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include <boost/python.hpp>

namespace parallel_dyn {

using Map = Eigen::Map<Eigen::VectorXd>;

namespace bp = boost::python;

// A contiguous float64 numpy array (or any buffer) of a given length, held for the owner's lifetime
// (the stepper or the law keeps writing into it).
class Buffer {
 public:
  Buffer(const bp::object& obj, Eigen::Index n, const char* what, bool writable) {
    const int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj.ptr(), &view_, flags) != 0) {
      PyErr_Clear();
      throw std::invalid_argument(std::string(what) + ": expected a contiguous" +
                                  (writable ? " writable" : "") + " float64 array");
    }
    if (view_.itemsize != 8 || view_.format == nullptr || std::string(view_.format) != "d" ||
        view_.len != n * 8) {
      PyBuffer_Release(&view_);
      throw std::invalid_argument(std::string(what) + ": expected a float64 array of length " +
                                  std::to_string(n));
    }
  }
  ~Buffer() { PyBuffer_Release(&view_); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Map map() { return Map(static_cast<double*>(view_.buf), view_.len / 8); }

 private:
  Py_buffer view_;
};

// Reads a 1-D float64 input without holding it (a new array comes every control period); release
// `view` after use.
inline Eigen::Map<const Eigen::VectorXd> read_input(PyObject* obj, Eigen::Index n, Py_buffer* view,
                                                   const char* what) {
  if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
    PyErr_Clear();
    throw std::invalid_argument(std::string(what) + ": expected a contiguous float64 array");
  }
  if (view->itemsize != 8 || view->format == nullptr || std::string(view->format) != "d" ||
      view->len != n * 8) {
    PyBuffer_Release(view);
    throw std::invalid_argument(std::string(what) + ": expected a float64 array of length " + std::to_string(n));
  }
  return Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(view->buf), n);
}

// An input of the current call, released at scope exit.
class Input {
 public:
  Input(const bp::object& obj, Eigen::Index n, const char* what) : map_(read_input(obj.ptr(), n, &view_, what)) {}
  ~Input() { PyBuffer_Release(&view_); }
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
  const Eigen::Map<const Eigen::VectorXd>& operator*() const { return map_; }
  double operator[](Eigen::Index i) const { return map_[i]; }

 private:
  Py_buffer view_;
  Eigen::Map<const Eigen::VectorXd> map_;
};

}  // namespace parallel_dyn
