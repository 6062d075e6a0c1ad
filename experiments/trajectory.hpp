// Trajectories prescribed to the models (ttgen compare): the thesis's validation motions, and
// CSV in and out, so a user's own trajectory can be compared.
#pragma once

#include "model.hpp"

#include <string>
#include <utility>
#include <vector>

namespace ttgen::experiments {

// A trajectory sampled at times t: q, qd, qdd per sample, coordinates in model order.
struct Trajectory {
  std::vector<std::string> coordinates;
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd;  // [sample][coordinate]
  int samples() const { return static_cast<int>(t.size()); }
};

// The thesis's validation trajectories, sampled every dt seconds (docs/VALIDATION.md):
//   quarter (no base angles): Fig. 3.8, 10 s — the thrust vector traces a square: alpha 0->30 deg,
//     beta 0->30 deg, alpha 30->0 deg, beta 30->0 deg, each a cycloid (eq. 3.13) of 2 s with 0.4 s
//     holds between; propeller speed 2600 RPM + 300 RPM sin(2 pi t / 5 s), in its spin direction;
//   spherical (psi, theta, phi present): Fig. 4.1, 20 s — the same square stretched to 20 s on all
//     four arms, and psi, theta, phi each 0->90->0 deg by two 5 s cycloids, psi on [0, 10] s,
//     theta on [5, 15] s, phi on [10, 20] s (overlapping: two base axes move at once on 5-15 s);
//   full (x, y, z present): the spherical trajectory plus a gentle translation (x 0->1->0 m on
//     [0, 20] s, y 0->0.5->0 m on [5, 15] s, z 0->0.5->0 m on [0, 20] s).
// Throws InputError for a coordinate it has no motion for.
Trajectory thesis_trajectory(const Model& model, double dt = 1e-3);

// CSV: a header row "t,q_<c>...,qd_<c>...,qdd_<c>..." (coordinates in model order), then one row
// per sample. Values are written so that they read back exactly.
std::string trajectory_csv(const Trajectory& trajectory);

// Reads a trajectory CSV: a header row naming t and q_<c>, qd_<c>, qdd_<c> for every coordinate c of
// the model (any column order; blank lines and lines starting with '#' are skipped), then at least
// two rows of finite numbers with t strictly increasing. `source` names the file in errors.
// Throws InputError naming the file, the column and the line.
Trajectory parse_trajectory_csv(const std::string& text, const std::string& source, const Model& model);
Trajectory read_trajectory_csv(const std::string& path, const Model& model);

// States to evaluate (ttgen eval --states): a CSV whose header names q_<c> and qd_<c> for every
// coordinate c (any order; other columns, such as compare's t and qdd_<c>, are ignored), then one
// row per state. `flag` names the option in errors; InputError names the file, column and line.
struct StateRow {
  std::vector<double> q, qd;
};
std::vector<StateRow> read_states_csv(const std::string& path, const std::string& flag, const Model& model);

// "alpha12" -> ("alpha", "12"): a coordinate's kind and its arm index (empty for the base).
std::pair<std::string, std::string> split_index(const std::string& name);

// "alpha1, beta1, gamma1": the model's coordinates, for messages.
std::string coordinate_list(const Model& model);

// text without leading and trailing white space.
std::string trim(const std::string& text);

}  // namespace ttgen::experiments
