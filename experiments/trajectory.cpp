#include "trajectory.hpp"

#include "profiles.hpp"
#include "report.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace ttgen::experiments {

namespace {

// A coordinate of a thesis trajectory: rest-to-rest moves (eq. 3.13) by `delta` over [t0, t0 + T],
// summed, or a propeller.
struct Move {
  double t0, T, delta;
};

struct Motion {
  std::vector<Move> moves;
  void add(double t0, double T, double delta) { moves.push_back(Move{t0, T, delta}); }
  // A propeller: speed spin (w0 + dw sin(2 pi t / P)), angle its integral from 0.
  bool propeller = false;
  double spin = 1, w0 = 0, dw = 0, P = 1;

  void at(double t, double& q, double& qd, double& qdd) const {
    q = qd = qdd = 0;
    if (propeller) {
      const double w = 2 * kPi / P;
      q = spin * (w0 * t + dw / w * (1 - std::cos(w * t)));
      qd = spin * (w0 + dw * std::sin(w * t));
      qdd = spin * dw * w * std::cos(w * t);
      return;
    }
    for (const Move& m : moves) {
      const CycloidFraction c = cycloid(t, m.t0, m.T);
      q += m.delta * c.r;
      qd += m.delta * c.rd;
      qdd += m.delta * c.rdd;
    }
  }
};

bool has_coordinate(const Model& model, const std::string& name) {
  for (const auto& c : model.coordinates)
    if (c.name == name) return true;
  return false;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string item;
  std::stringstream ss(line);
  while (std::getline(ss, item, ',')) fields.push_back(trim(item));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

bool parse_double(const std::string& text, double& v) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace

std::string coordinate_list(const Model& model) {
  std::string s;
  for (const auto& c : model.coordinates) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

std::pair<std::string, std::string> split_index(const std::string& name) {
  size_t k = name.size();
  while (k > 0 && std::isdigit(static_cast<unsigned char>(name[k - 1]))) --k;
  return {name.substr(0, k), name.substr(k)};
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

namespace {

// The rows of a CSV text that hold a header or data: (line number, fields); blank lines and
// lines starting with '#' are skipped, a trailing CR dropped.
std::vector<std::pair<int, std::vector<std::string>>> csv_rows(const std::string& text) {
  std::vector<std::pair<int, std::vector<std::string>>> rows;
  std::stringstream lines(text);
  std::string line;
  for (int line_no = 1; std::getline(lines, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string stripped = trim(line);
    if (stripped.empty() || stripped[0] == '#') continue;
    rows.emplace_back(line_no, split_fields(line));
  }
  return rows;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Trajectory thesis_trajectory(const Model& model, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("--dt: expected a positive time step, got " + exact_number(dt));
  const bool base = has_coordinate(model, "psi") || has_coordinate(model, "theta") || has_coordinate(model, "phi");
  const double k = base ? 2 : 1;  // Fig. 3.8 over 10 s; stretched to 20 s for Fig. 4.1 (sec. 4.8)
  const double duration = 10 * k;
  const double hold = 0.4 * k, leg = 2 * k, side = 30 * kDeg;

  std::vector<Motion> motions;
  for (const auto& c : model.coordinates) {
    const auto [kind, index] = split_index(c.name);
    Motion m;
    if (c.fast) {
      m.propeller = true;
      m.spin = c.spin;
      m.w0 = 2600 * kRpm;  // hover (thesis sec. 3.1.2, footnote 1)
      m.dw = 300 * kRpm;
      m.P = 5 * k;
    } else if (kind == "alpha" && !index.empty()) {
      m.add(hold, leg, side);
      m.add(hold + 2 * (leg + hold), leg, -side);
    } else if (kind == "beta" && !index.empty()) {
      m.add(hold + (leg + hold), leg, side);
      m.add(hold + 3 * (leg + hold), leg, -side);
    } else if (c.name == "psi") {
      m.add(0, 5, 90 * kDeg);
      m.add(5, 5, -90 * kDeg);
    } else if (c.name == "theta") {
      m.add(5, 5, 90 * kDeg);
      m.add(10, 5, -90 * kDeg);
    } else if (c.name == "phi") {
      m.add(10, 5, 90 * kDeg);
      m.add(15, 5, -90 * kDeg);
    } else if (c.name == "x") {
      m.add(0, 10, 1.0);
      m.add(10, 10, -1.0);
    } else if (c.name == "y") {
      m.add(5, 5, 0.5);
      m.add(10, 5, -0.5);
    } else if (c.name == "z") {
      m.add(0, 10, 0.5);
      m.add(10, 10, -0.5);
    } else {
      throw InputError("--trajectory: thesis: no thesis motion for coordinate '" + c.name + "' of variant " +
                       model.variant + " (it knows x, y, z, psi, theta, phi, alpha<i>, beta<i> and propellers); "
                       "give the trajectory as a CSV file");
    }
    motions.push_back(m);
  }

  Trajectory tr;
  for (const auto& c : model.coordinates) tr.coordinates.push_back(c.name);
  const long samples = static_cast<long>(std::floor(duration / dt + 1e-9)) + 1;
  if (samples < 2 || samples > 10000000)
    throw InputError("--dt: " + exact_number(dt) + " s gives " + std::to_string(samples) + " samples over " +
                     exact_number(duration) + " s (expected 2 to 10^7)");
  const int n = model.size();
  for (long s = 0; s < samples; ++s) {
    const double t = static_cast<double>(s) * dt;
    std::vector<double> q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) motions[i].at(t, q[i], qd[i], qdd[i]);
    tr.t.push_back(t);
    tr.q.push_back(std::move(q));
    tr.qd.push_back(std::move(qd));
    tr.qdd.push_back(std::move(qdd));
  }
  return tr;
}

std::string trajectory_csv(const Trajectory& tr) {
  std::string out = "t";
  for (const char* prefix : {"q_", "qd_", "qdd_"})
    for (const auto& c : tr.coordinates) out += "," + std::string(prefix) + c;
  out += "\n";
  for (int s = 0; s < tr.samples(); ++s) {
    out += exact_number(tr.t[s]);
    for (const auto* v : {&tr.q[s], &tr.qd[s], &tr.qdd[s]})
      for (double x : *v) out += "," + exact_number(x);
    out += "\n";
  }
  return out;
}

Trajectory parse_trajectory_csv(const std::string& text, const std::string& source, const Model& model) {
  const int n = model.size();
  const std::string expected = "the header must name t and q_<c>, qd_<c>, qdd_<c> for each coordinate c of variant " +
                               model.variant + " (" + coordinate_list(model) + ")";
  // column name -> (kind: 0 t, 1 q, 2 qd, 3 qdd; coordinate)
  std::map<std::string, std::pair<int, int>> wanted = {{"t", {0, -1}}};
  for (int i = 0; i < n; ++i) {
    const std::string& c = model.coordinates[i].name;
    wanted["q_" + c] = {1, i};
    wanted["qd_" + c] = {2, i};
    wanted["qdd_" + c] = {3, i};
  }

  std::vector<std::pair<int, int>> columns;  // per CSV column
  std::vector<std::string> names;
  Trajectory tr;
  for (const auto& c : model.coordinates) tr.coordinates.push_back(c.name);
  bool header = false;
  for (const auto& [line_no, fields] : csv_rows(text)) {
    if (!header) {
      header = true;
      std::set<std::string> seen;
      for (size_t k = 0; k < fields.size(); ++k) {
        const std::string& f = fields[k];
        const auto it = wanted.find(f);
        if (it == wanted.end())
          throw InputError(source + ": column '" + f + "' (header, line " + std::to_string(line_no) + ", column " +
                           std::to_string(k + 1) + ") is not expected: " + expected);
        if (!seen.insert(f).second)
          throw InputError(source + ": column '" + f + "' appears twice in the header (line " + std::to_string(line_no) +
                           ")");
        columns.push_back(it->second);
        names.push_back(f);
      }
      for (const auto& [name, what] : wanted)
        if (!seen.count(name)) throw InputError(source + ": column '" + name + "' is missing: " + expected);
      continue;
    }
    if (fields.size() != columns.size())
      throw InputError(source + ": line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                       " fields, but the header names " + std::to_string(columns.size()) + " columns");
    double t = 0;
    std::vector<double> q(n), qd(n), qdd(n);
    for (size_t k = 0; k < fields.size(); ++k) {
      double v = 0;
      if (!parse_double(fields[k], v))
        throw InputError(source + ": column '" + names[k] + "', line " + std::to_string(line_no) + ": '" + fields[k] +
                         "' is not a number");
      if (!std::isfinite(v))
        throw InputError(source + ": column '" + names[k] + "', line " + std::to_string(line_no) + ": '" + fields[k] +
                         "' is not finite");
      const auto [kind, i] = columns[k];
      (kind == 0 ? t : kind == 1 ? q[i] : kind == 2 ? qd[i] : qdd[i]) = v;
    }
    if (!tr.t.empty() && !(t > tr.t.back()))
      throw InputError(source + ": column 't', line " + std::to_string(line_no) + ": t = " + exact_number(t) +
                       " does not follow the previous row's " + exact_number(tr.t.back()) +
                       " (t must increase strictly)");
    tr.t.push_back(t);
    tr.q.push_back(std::move(q));
    tr.qd.push_back(std::move(qd));
    tr.qdd.push_back(std::move(qdd));
  }
  if (!header) throw InputError(source + ": no header row (" + expected + ")");
  if (tr.samples() < 2)
    throw InputError(source + ": " + std::to_string(tr.samples()) + " data row(s); at least 2 are needed");
  return tr;
}

Trajectory read_trajectory_csv(const std::string& path, const Model& model) {
  std::ifstream in(path, std::ios::binary);
  struct stat st{};
  if (!in || stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw InputError("--trajectory: '" + path + "' cannot be read (expected 'thesis' or a CSV file)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_trajectory_csv(ss.str(), path, model);
}

std::vector<StateRow> read_states_csv(const std::string& path, const std::string& flag, const Model& model) {
  std::ifstream in(path, std::ios::binary);
  struct stat st{};
  if (!in || stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw InputError(flag + ": '" + path + "' cannot be read (expected a CSV file of states)");
  const int n = model.size();
  std::map<std::string, std::pair<int, int>> wanted;  // column -> (0 q, 1 qd; coordinate)
  for (int i = 0; i < n; ++i) {
    wanted["q_" + model.coordinates[i].name] = {0, i};
    wanted["qd_" + model.coordinates[i].name] = {1, i};
  }
  std::vector<std::pair<int, int>> columns;  // per CSV column; (-1, -1) ignored
  std::vector<std::string> names;
  std::vector<StateRow> rows;
  std::stringstream text;
  text << in.rdbuf();
  bool header = false;
  for (const auto& [line_no, fields] : csv_rows(text.str())) {
    if (!header) {
      header = true;
      std::set<std::string> seen;
      for (const std::string& f : fields) {
        const auto it = wanted.find(f);
        columns.push_back(it == wanted.end() ? std::make_pair(-1, -1) : it->second);
        names.push_back(f);
        if (it != wanted.end() && !seen.insert(f).second)
          throw InputError(path + ": column '" + f + "' appears twice in the header (line " + std::to_string(line_no) + ")");
      }
      for (const auto& [name, what] : wanted)
        if (!seen.count(name))
          throw InputError(path + ": column '" + name + "' is missing: " + flag + " needs q_<c> and qd_<c> for each coordinate c of variant " +
                           model.variant + " (" + coordinate_list(model) + ")");
      continue;
    }
    if (fields.size() != columns.size())
      throw InputError(path + ": line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                       " fields, but the header names " + std::to_string(columns.size()) + " columns");
    StateRow row{std::vector<double>(n), std::vector<double>(n)};
    for (size_t k = 0; k < fields.size(); ++k) {
      const auto [kind, i] = columns[k];
      if (kind < 0) continue;
      double v = 0;
      if (!parse_double(fields[k], v) || !std::isfinite(v))
        throw InputError(path + ": column '" + names[k] + "', line " + std::to_string(line_no) + ": '" + fields[k] +
                         "' is not a finite number");
      (kind == 0 ? row.q : row.qd)[i] = v;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(path + ": no states (expected a header row, then one row per state)");
  return rows;
}

}  // namespace ttgen::experiments
