#include "factor_plan.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace ttgen {

namespace {

using Pattern = std::vector<std::vector<bool>>;
using SchurTerms = std::map<std::pair<int, int>, std::vector<int>>;  // (i, j) in the order's indices -> pivots

// Eliminates order[kept..] from the last to the first over `pattern` (symmetric, in the order's
// indices), which gains the fill-in. order[0..kept) stay: what the eliminations subtract from
// their entries goes to `schur`. A row's columns are listed the eliminated coordinates first,
// then the staying ones, each ascending.
std::vector<FactorPlan::Step> eliminate(const std::vector<int>& order, int kept, Pattern& pattern, SchurTerms& schur) {
  std::vector<FactorPlan::Step> steps;
  for (int k = static_cast<int>(order.size()) - 1; k >= kept; --k) {
    if (!pattern[k][k]) throw std::logic_error("M has a structural zero on its diagonal");
    std::vector<int> columns;
    for (int c = kept; c < k; ++c)
      if (pattern[k][c]) columns.push_back(c);
    for (int c = 0; c < kept; ++c)
      if (pattern[k][c]) columns.push_back(c);
    FactorPlan::Step step{order[k], {}, {}};
    for (int c : columns) step.columns.push_back(order[c]);
    for (int i : columns)
      for (int j : columns) {
        if (j > i) continue;
        if (i < kept) {
          schur[{i, j}].push_back(order[k]);
          continue;
        }
        step.updates.push_back({order[i], order[j], !pattern[i][j]});
        pattern[i][j] = pattern[j][i] = true;
      }
    steps.push_back(step);
  }
  return steps;
}

// M's pattern among `order`'s coordinates, in its indices.
Pattern among(const Pattern& nz, const std::vector<int>& order) {
  Pattern p(order.size(), std::vector<bool>(order.size()));
  for (size_t a = 0; a < order.size(); ++a)
    for (size_t b = 0; b < order.size(); ++b) p[a][b] = nz[order[a]][order[b]];
  return p;
}

// A block's plan but for its Schur entries' fill-in (the root's pattern decides it).
FactorPlan::Block plan_block(const Pattern& nz, const Lanes& lanes, const std::vector<FactorPlan::Place>& places) {
  const int n = static_cast<int>(nz.size());
  FactorPlan::Block b;
  b.lanes = lanes;
  std::set<int> root;
  for (const auto& lane : lanes)
    for (int c : lane)
      for (int r = 0; r < n; ++r)
        if (nz[c][r] && places[r].block < 0) root.insert(r);
  b.root.assign(root.begin(), root.end());
  const int R = static_cast<int>(b.root.size()), J = b.lane_size();
  // The block's coordinates in the order's indices: the root's first (they stay), then the first
  // lane's; its pattern is the lanes' united.
  std::vector<int> order = b.root;
  order.insert(order.end(), lanes[0].begin(), lanes[0].end());
  Pattern pattern(R + J, std::vector<bool>(R + J, false));
  for (const auto& lane : lanes) {
    std::vector<int> coordinates = b.root;
    coordinates.insert(coordinates.end(), lane.begin(), lane.end());
    const Pattern p = among(nz, coordinates);
    for (int a = R; a < R + J; ++a)
      for (int c = 0; c < R + J; ++c)
        if (p[a][c]) pattern[a][c] = pattern[c][a] = true;
  }
  for (int j = R; j < R + J; ++j) {
    for (int j2 = R; j2 <= j; ++j2)
      if (pattern[j][j2]) b.entries.push_back({order[j], order[j2]});
    for (int r = 0; r < R; ++r)
      if (pattern[j][r]) b.entries.push_back({order[j], order[r]});
  }
  SchurTerms schur;
  b.steps = eliminate(order, R, pattern, schur);
  for (const auto& [at, pivots] : schur) b.schur.push_back({order[at.first], order[at.second], pivots, false});
  return b;
}

}  // namespace

int FactorPlan::l_count() const {
  int count = 0;
  for (const auto& row : l) count += static_cast<int>(std::count(row.begin(), row.end(), true));
  return count;
}

int FactorPlan::in_first_lane(int c) const {
  const Place& p = places[c];
  return p.block < 0 ? c : blocks[p.block].lanes[0][p.index];
}

FactorPlan plan_factorization(const Pattern& nz, const std::vector<bool>& has_h, const std::vector<Lanes>& lanes) {
  const int n = static_cast<int>(nz.size());
  FactorPlan plan;
  plan.places.resize(n);
  for (size_t g = 0; g < lanes.size(); ++g)
    for (size_t lane = 0; lane < lanes[g].size(); ++lane)
      for (size_t index = 0; index < lanes[g][lane].size(); ++index)
        plan.places[lanes[g][lane][index]] = {static_cast<int>(g), static_cast<int>(lane), static_cast<int>(index)};
  for (int c = 0; c < n; ++c)
    if (plan.places[c].block < 0) plan.root.push_back(c);
  plan.l.assign(n, std::vector<bool>(n, false));
  long updates = 0;  // the terms l_k_i a_k_j subtracted, every lane's
  // L's entries, the fill-in and the updates of `steps`, in the coordinates `to` maps theirs to.
  const auto record = [&](const std::vector<FactorPlan::Step>& steps, const auto& to) {
    for (const FactorPlan::Step& step : steps) {
      for (int c : step.columns) plan.l[to(step.pivot)][to(c)] = true;
      for (const FactorPlan::Update& u : step.updates)
        if (u.fill) plan.fill.push_back({to(u.i), to(u.j)});
      updates += static_cast<long>(step.updates.size());
    }
  };

  Pattern root_nz = nz;  // with the fill-in the blocks' Schur terms bring
  for (size_t g = 0; g < lanes.size(); ++g) {
    FactorPlan::Block b = plan_block(nz, lanes[g], plan.places);
    for (const auto& lane : b.lanes)
      record(b.steps, [&](int c) { return plan.places[c].block == static_cast<int>(g) ? lane[plan.places[c].index] : c; });
    for (FactorPlan::SchurEntry& e : b.schur) {
      e.fill = !root_nz[e.i][e.j];
      if (e.fill) plan.fill.push_back({e.i, e.j});
      root_nz[e.i][e.j] = root_nz[e.j][e.i] = true;
      updates += static_cast<long>(e.pivots.size()) * b.lane_count();
    }
    plan.blocks.push_back(b);
  }
  SchurTerms none;
  Pattern pattern = among(root_nz, plan.root);
  plan.root_steps = eliminate(plan.root, 0, pattern, none);
  record(plan.root_steps, [](int c) { return c; });

  // Each pivot's 1/d_k is a division, each entry of L a multiply, each update a multiply and a
  // subtraction, but the first value of a fill-in entry subtracts from nothing.
  const long entries = plan.l_count(), fill = static_cast<long>(plan.fill.size());
  plan.factorization = {updates - fill, entries + updates, n, 0};
  // Each entry of L is a multiply and a subtraction in each solve; tau - h one subtraction per
  // nonzero h, and D^-1 z one multiply per coordinate.
  const long h = std::count(has_h.begin(), has_h.end(), true);
  plan.solves = {2 * entries + h, 2 * entries + n, 0, 0};
  return plan;
}

}  // namespace ttgen
