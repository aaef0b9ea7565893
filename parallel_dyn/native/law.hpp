// A control law the compiled closed loop (simulation_loop.cpp) calls every control period.
#pragma once

#include <Eigen/Core>

namespace parallel_dyn {

class Law {
 public:
  virtual ~Law() = default;
  virtual Eigen::Index n() const = 0;
  // Efforts for time t [s], measured qa, va and the reference qa_d, va_d, aa_d, each n values, and
  // ff the precomputed feed-forward of this period (nullptr when there is none). Returns n values
  // owned by the law, valid until the next call.
  virtual const double* compute(double t, const double* qa, const double* va, const double* qd,
                                const double* vd, const double* ad, const double* ff) = 0;
  // Whether compute uses ff; a law that needs it cannot run on a reference without one.
  virtual bool needs_feedforward() const { return false; }
  // Called before compute with the period's index k and the plant's full state (q, v) at its start,
  // for a law that reads exact sensors beyond the actuated ones, or its own per-period reference.
  virtual void observe(long /*k*/, const double* /*q*/, const double* /*v*/) {}
};

}  // namespace parallel_dyn
