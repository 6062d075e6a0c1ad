// The joint torques a prescribed trajectory needs, from MuJoCo's inverse dynamics with the
// measured (CAD) parameters, as Simscape was in the thesis (sec. 3.2.6 and 4.8), and from our
// models (exact or with the thesis's rules, either parameter set); the error of each model per
// coordinate, instantaneous and averaged over a propeller revolution. docs/VALIDATION.md
// describes the experiment; experiments/compare.cpp is the command around it.
#pragma once

#include "model.hpp"
#include "trajectory.hpp"

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace ttgen::experiments {

// One of our models as an inverse-dynamics function tau = M qdd + C qd + f + d + g, evaluated by
// the straight-line Program of its equations with the parameter values substituted.
class ModelTorques {
 public:
  ModelTorques(const std::string& model_file, const std::string& variant, const std::string& rules,
               const std::string& params);
  ~ModelTorques();
  ModelTorques(ModelTorques&&) noexcept;
  ModelTorques& operator=(ModelTorques&&) noexcept;
  int size() const;
  // tau for one sample (arrays of size()).
  void operator()(const double* q, const double* qd, const double* qdd, double* tau) const;
  double seconds() const;  // derivation + program construction time

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// MuJoCo's inverse dynamics of the model's MJCF (to_mjcf) with the propeller thrust and drag:
// tau = qfrc_inverse (M qacc + qfrc_bias) minus the generalized force of thrust c_p gd^2 along the
// propeller axis at the hub site and drag -c_t gd |gd| about it (mj_applyFT), i.e. the actuator
// torques that realize the motion under our convention M qdd + C qd + f + d + g = tau.
class MujocoTorques {
 public:
  explicit MujocoTorques(const Model& model);
  ~MujocoTorques();
  MujocoTorques(const MujocoTorques&) = delete;
  MujocoTorques& operator=(const MujocoTorques&) = delete;
  int size() const;
  void operator()(const double* q, const double* qd, const double* qdd, double* tau) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A model compared against the MuJoCo reference: a name, a rule set and a parameter set.
struct ComparedModel {
  std::string name, rules, params;
  std::string meaning;  // one line: what its error measures
};
// exact-<measured> (the zero reference), exact-<predicted>, thesis (thesis rules, predicted
// parameters: the thesis's model), thesis-<measured>, then each rule alone with the measured
// parameters; with `applies_to`, only the exact models for a model without a fast joint (no rule
// applies). The defaults are the copter's sets: cad (Appendix A) and ideal (the thesis's assumptions).
std::vector<ComparedModel> compared_models(const std::string& measured = "cad", const std::string& predicted = "ideal",
                                          const Model* applies_to = nullptr);

// Torques of every model and of MuJoCo along a trajectory; errors per model and coordinate.
struct Comparison {
  std::vector<std::string> coordinates;
  std::vector<ComparedModel> models;
  std::vector<double> t;
  std::string measured_params;                               // parameter set of the MuJoCo reference
  std::vector<std::vector<double>> measured;                 // [sample][coordinate], MuJoCo
  std::vector<std::vector<std::vector<double>>> predicted;   // [model][sample][coordinate]
  // Per model and coordinate (N m, or N for a prismatic coordinate): error = predicted - measured.
  // The averaged ones are over the samples at least one revolution from either end (where the
  // averaging windows are centred).
  std::vector<std::vector<double>> rms, max, rms_averaged, max_averaged;
  std::vector<double> measured_rms, measured_max;            // per coordinate, for scale
  std::vector<int> window_source;                            // per coordinate: the propeller
                                                             // coordinate whose revolution sets
                                                             // its averaging window
  std::vector<double> model_seconds;                         // derivation time per model
};

// Runs the comparison. `progress` (may be null) gets one line per model as it is derived.
Comparison compare_torques(const std::string& model_file, const std::string& variant, const Trajectory& trajectory,
                           const std::vector<ComparedModel>& models, std::ostream* progress = nullptr,
                           const std::string& measured = "cad");

// Average of x(t) over a propeller revolution: the moving mean over one revolution, at sample k
// the mean of x over [t_k - T/2, t_k + T/2] with T = 2 pi / |speed_k| (at most max_window
// seconds; the window shifted to lie inside [t_0, t_N-1] near the ends, the whole range if that is
// shorter), applied twice (a triangular window two revolutions wide). One pass removes a term
// periodic in the propeller angle exactly only if its amplitude is constant; a second pass also
// cancels the linear drift of the amplitude (the arms' speeds change), which a single pass leaves
// as ~1e-3 of the oscillation. x is integrated exactly as piecewise linear between samples.
std::vector<double> revolution_average(const std::vector<double>& t, const std::vector<double>& x,
                                       const std::vector<double>& speed, double max_window = 1.0);

}  // namespace ttgen::experiments
