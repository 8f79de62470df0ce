// The controllers of a loop description, behind AnyController, for plants whose chain has 2 or 3
// states.
#include <stdexcept>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/pid.hpp"
#include "frictionctl/control/super_twisting.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/sim/loop_run.hpp"

namespace frictionctl::loop_detail {

namespace {

template <typename C>
std::shared_ptr<const AnyController<C::ny>> model(const json& section, const std::string& prefix) {
  return std::make_shared<ControllerModel<C>>(C(params_from<typename C::Params>(section, prefix)));
}

template <int N>
std::shared_ptr<const AnyController<N>> make_controller(const json& section, const std::string& name) {
  const std::string type = section.at("type").get<std::string>();
  const std::string prefix = name + ".";
  if (type == "ihosmc") return model<Cascade<double, N>>(section, prefix);
  if (type == "twisting") return model<Twisting<double, N>>(section, prefix);
  if (type == "super-twisting") return model<SuperTwisting<double, N>>(section, prefix);
  if (type == "pid") return model<Pid<double, N>>(section, prefix);
  if (type == "none") return model<NullController<double, N>>(section, prefix);
  throw std::invalid_argument(prefix + "type = '" + type + "': unknown controller");
}

template <typename M>
std::shared_ptr<const FrictionCurve> curve(const json& section) {
  return std::make_shared<FrictionCurveModel<M>>(M(params_from<typename M::Params>(section, "compensation.")));
}

/// The friction model of a compensation section, as a steady curve.
std::shared_ptr<const FrictionCurve> make_curve(const json& section) {
  json values = section;
  const std::string model = values.at("model").get<std::string>();
  values.erase("inertia");
  values.erase("band");
  if (model == Coulomb<double>::name) return curve<Coulomb<double>>(values);
  if (model == Dahl<double>::name) return curve<Dahl<double>>(values);
  if (model == Stribeck<double>::name) return curve<Stribeck<double>>(values);
  if (model == LuGre<double>::name) return curve<LuGre<double>>(values);
  if (model == StickSlip<double>::name) return curve<StickSlip<double>>(values);
  if (model == ElastoPlastic<double>::name) return curve<ElastoPlastic<double>>(values);
  if (model == MaxwellSlipN<double>::name) return curve<MaxwellSlipN<double>>(values);
  if (model == GmsN<double>::name) return curve<GmsN<double>>(values);
  throw std::invalid_argument("compensation.model = '" + model +
                              "': a registered model without a library steady curve cannot be fed forward");
}

}  // namespace

template <int N>
Schedule<N> build_schedule(const json& desc) {
  std::vector<typename Schedule<N>::Stage> stages;
  for (const json& st : desc.at("schedule")) {
    typename Schedule<N>::Stage s;
    s.t_on = st.at("t").get<double>();
    s.bumpless = st.at("bumpless").get<bool>();
    const std::string name = st.at("controller").get<std::string>();
    s.controller = name == "none" ? make_controller<N>(json{{"type", "none"}}, name)
                                  : make_controller<N>(desc.at(name), name);
    stages.push_back(std::move(s));
  }
  Schedule<N> sched(std::move(stages));  // checks the capacity
  if (desc.contains("compensation")) {
    const json& c = desc["compensation"];
    FrictionFeedforward ff;
    ff.curve = make_curve(c);
    ff.inertia = c.at("inertia").get<double>();
    ff.band = c.at("band").get<double>();
    ff.channel = 1;  // the velocity y2 of every plant's chain
    sched.set_feedforward(std::move(ff));
  }
  return sched;
}

template Schedule<2> build_schedule<2>(const json&);
template Schedule<3> build_schedule<3>(const json&);

template <int N>
MeasurementParams<double, N> build_measurement(const json& desc) {
  MeasurementParams<double, N> m;
  if (desc.contains("sensors"))
    for (int i = 0; i < N; ++i) {
      const std::string ch = "y" + std::to_string(i + 1);
      if (!desc["sensors"].contains(ch)) continue;
      m.sensed[i] = true;
      m.sensor[i] = params_from<SensorParams<double>>(desc["sensors"][ch], "sensors." + ch + ".");
    }
  if (desc.contains("differentiator")) {
    json d = desc["differentiator"];
    m.differentiate = true;
    m.channel = d.at("channel").get<int>();
    d.erase("channel");
    m.differentiator = params_from<DifferentiatorParams<double>>(d, "differentiator.");
  }
  const ParamError e = m.validate();
  if (!e.ok()) throw std::invalid_argument(io::format_error(e, desc.contains("differentiator") ? "differentiator." : "sensors."));
  return m;
}

template MeasurementParams<double, 2> build_measurement<2>(const json&);
template MeasurementParams<double, 3> build_measurement<3>(const json&);

}  // namespace frictionctl::loop_detail
