// A loop whose plant is fc.ChainedPlant (f and g written in Python) in the compiled simulator:
// the description's controllers, schedule, signals, sensors and integrators, with the plant's
// right-hand side calling back into Python.
//
// The plant is compiled once for every size n <= kMaxChainedStates and chain j = 2, 3 (the loop's
// state has a compile-time plant part), so the integrators see exactly the plant's n states: their
// error norms are the same as for a library plant of that size (padding with constant states would
// dilute them). The run happens on the worker thread of fc.run (the GIL released), so every call
// into Python takes the GIL first. Nothing
// here is noexcept: an exception raised by f or g travels through the integrator (CVODE's wrapper
// stores it at its C boundary and rethrows it) and reaches the caller unchanged.
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "frictionctl/sim/loop_run.hpp"
#include "plant_binding.hpp"

namespace py = pybind11;
namespace fc = frictionctl;

namespace {

using fc::py_bind::PyChained;
constexpr int kCap = fc::loop_detail::kMaxChainedStates;

/// PyChained as a compiled plant type with N states and a chain of J, for DynLoop.
template <int N, int J>
class PyLoopPlant {
 public:
  using scalar_type = double;
  using friction_type = fc::BuiltinFriction;
  static constexpr int n_chain = J;
  static constexpr int nx = N;
  using State = fc::Vec<double, nx>;
  static constexpr const char* name = "chained";

  /// `c` (with n = N, j = J) must outlive the plant and its copies: the caller holds the Python
  /// object for the run.
  PyLoopPlant(const PyChained* c, const State& x0) : c_(c), x0_(x0) {}

  void deriv(const State& x, double u, double d, State& dx) const {
    Eigen::VectorXd xs = x, f(N);
    {
      py::gil_scoped_acquire gil;
      c_->deriv(xs, u, d, f);
    }
    dx = f;
  }

  /// Central differences (f and g are opaque), as PyChained::jacobian.
  void jacobian(const State& x, double u, double d, fc::Mat<double, nx>& Jm) const {
    fc::py_bind::central_jacobian([&](const State& xx, State& dx) { deriv(xx, u, d, dx); }, x, Jm);
  }

  /// The chained form has no separate friction channel (friction is inside f): the F column is 0.
  double friction_force(const State&, double, double) const { return 0.0; }
  State initial_state() const { return x0_; }

 private:
  const PyChained* c_;
  State x0_;
};

/// The run on PyLoopPlant<n, J>, for the n of `c` (J <= n <= kCap).
template <int J, int N = J>
fc::RunResult run_sized(const nlohmann::json& desc, const PyChained& c, const fc::RunSettings& opt,
                        fc::RunControl* control) {
  if constexpr (N > kCap) {
    throw std::invalid_argument("plant.n = " + std::to_string(c.n) + ": must be <= " + std::to_string(kCap));
  } else {
    if (c.n != N) return run_sized<J, N + 1>(desc, c, opt, control);
    using Plant = PyLoopPlant<N, J>;
    const auto x0v = desc.at("plant").at("x0").get<std::vector<double>>();
    typename Plant::State x0;
    for (int i = 0; i < N; ++i) x0(i) = x0v.at(static_cast<std::size_t>(i));
    return fc::loop_detail::PlantRunner<Plant>::run_plant(desc, Plant(&c, x0), opt, control);
  }
}

}  // namespace

/// Runs a normalised description whose plant section is "chained" with the callables of `plant`
/// (an fc.ChainedPlant whose n and j must be the section's). Called without the GIL.
fc::RunResult run_chained_loop(const nlohmann::json& desc, const PyChained& c, const fc::RunSettings& opt,
                               fc::RunControl* control) {
  const nlohmann::json& p = desc.at("plant");
  if (p.at("type").get<std::string>() != "chained")
    throw std::invalid_argument("plant.type = '" + p.at("type").get<std::string>() +
                                "': an fc.ChainedPlant was given for a loop whose plant is not 'chained'");
  const int n = p.at("n").get<int>(), j = p.at("j").get<int>();
  if (n != c.n || j != c.j)
    throw std::invalid_argument("plant: the description has n = " + std::to_string(n) + ", j = " + std::to_string(j) +
                                ", the fc.ChainedPlant given n = " + std::to_string(c.n) + ", j = " +
                                std::to_string(c.j) + "; set plant.n and plant.j to the plant's");
  return j == 3 ? run_sized<3>(desc, c, opt, control) : run_sized<2>(desc, c, opt, control);
}
