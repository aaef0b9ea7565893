// A compiled law of a user's package: tau = k (qa_d - qa), derived from parallel_dyn's core Law (the core
// module's bound class: boost.python's registry is shared between the modules).
#include <boost/python.hpp>

#include <vector>

#include <Eigen/Core>

#include "law.hpp"

namespace {

class GainLaw : public parallel_dyn::Law {
 public:
  GainLaw(double k, Eigen::Index n) : k_(k), tau_(n) {}
  Eigen::Index n() const override { return tau_.size(); }
  const double* compute(double, const double* qa, const double*, const double* qd, const double*,
                        const double*, const double*) override {
    for (Eigen::Index i = 0; i < tau_.size(); ++i) tau_[i] = k_ * (qd[i] - qa[i]);
    return tau_.data();
  }
  boost::python::list step(const boost::python::list& qa, const boost::python::list& qd) {
    std::vector<double> a(tau_.size()), d(tau_.size());
    for (Eigen::Index i = 0; i < tau_.size(); ++i) {
      a[i] = boost::python::extract<double>(qa[i]);
      d[i] = boost::python::extract<double>(qd[i]);
    }
    const double* t = compute(0.0, a.data(), nullptr, d.data(), nullptr, nullptr, nullptr);
    boost::python::list out;
    for (Eigen::Index i = 0; i < tau_.size(); ++i) out.append(t[i]);
    return out;
  }

 private:
  double k_;
  Eigen::VectorXd tau_;
};

}  // namespace

BOOST_PYTHON_MODULE(_gain_law) {
  namespace bp = boost::python;
  bp::class_<GainLaw, bp::bases<parallel_dyn::Law>, boost::noncopyable>(
      "GainLaw", "tau = k (qa_d - qa)", bp::init<double, Eigen::Index>((bp::arg("k"), "n")))
      .def("step", &GainLaw::step, (bp::arg("qa"), "qa_d"));
}
