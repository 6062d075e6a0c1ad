// The plan of forward_dynamics's sparse factorization M = L^T D L (L unit lower triangular) and of
// its two triangular solves, made from M's structural nonzeros alone: the order the coordinates
// are eliminated in, each elimination's row of L and the entries it updates, the fill-in (entries
// zero in M that L needs) and the operations the emitted code runs. It is plain data, without a
// string: the emitter (emit.cpp) prints it, and tests/test_factor_plan.cpp checks it on patterns
// worked out by hand.
//
// The repeated subtrees' lanes are eliminated first, side by side (each lane's last coordinate
// first); what they leave the coordinates in no lane (the root's) is summed over the lanes, and
// the root's are eliminated last, from the last. On a tree in parent-before-child order, fill-in
// only lands between a coordinate's ancestors (the entries MuJoCo's mj_factorM keeps), e.g. the
// free base's x-y entry, zero in M.
#pragma once

#include "program.hpp"

#include <utility>
#include <vector>

namespace ttgen {

// The members of a repeated subtree, one lane each: per lane its coordinates, in the same order in
// every lane. The lanes couple in M only each within itself and to coordinates in no lane.
using Lanes = std::vector<std::vector<int>>;

struct FactorPlan {
  // a_i_j -= l_k_i a_k_j in the elimination of k (i is eliminated before j, or is j). fill: a_i_j
  // is zero in M and this is its first value.
  struct Update {
    int i, j;
    bool fill;
  };
  // The elimination of pivot k: d_k = a_k_k, L's row l_k_c = a_k_c / d_k over `columns` (the
  // coordinates eliminated after k that a_k_c couples it to: a lane's own in its order, then the
  // root's ascending), then the updates of the entries among those.
  struct Step {
    int pivot;
    std::vector<int> columns;
    std::vector<Update> updates;
  };
  // An entry a_i_j of the root's that a block's eliminations change: less l_k_i a_k_j of each of
  // `pivots`, in every lane. fill: zero in M, first written by these terms.
  struct SchurEntry {
    int i, j;
    std::vector<int> pivots;
    bool fill;
  };
  // A repeated subtree's lanes. Its entries and steps are written in its first lane's coordinates
  // (every lane's are the same in its own) over the union of the lanes' patterns.
  struct Block {
    Lanes lanes;
    std::vector<int> root;  // the root's coordinates the lanes couple to, ascending
    // M's entries in a lane, in the order of the block's slots: (i, j), i in the lane and j before
    // it there, or j the root's
    std::vector<std::pair<int, int>> entries;
    std::vector<Step> steps;        // the lane's coordinates, the last first
    std::vector<SchurEntry> schur;  // ascending (i, j)
    int lane_count() const { return static_cast<int>(lanes.size()); }
    int lane_size() const { return static_cast<int>(lanes[0].size()); }
  };
  // Where a coordinate is: its block, its lane and its place in the lane; block -1 for the root's.
  struct Place {
    int block = -1, lane = -1, index = -1;
  };

  std::vector<Place> places;     // per coordinate
  std::vector<Block> blocks;
  std::vector<int> root;         // the coordinates in no lane, ascending
  std::vector<Step> root_steps;  // after the blocks', the last first
  std::vector<std::vector<bool>> l;       // L off its diagonal: l[k][c] for the entry l_k_c, every lane's
  std::vector<std::pair<int, int>> fill;  // L's entries (k, c) zero in M, every lane's
  // What the emitted code computes: D^-1 and L; then L^T z = tau - h and L qdd = D^-1 z.
  OpCount factorization, solves;

  int l_count() const;  // L's entries off the diagonal
  // A coordinate's counterpart in its block's first lane (a root coordinate is its own).
  int in_first_lane(int c) const;
};

// nz: M's structural nonzeros (n x n, symmetric, the diagonal's nonzero); has_h: the coordinates
// whose h is nonzero (the right-hand side's pattern); lanes: the repeated subtrees' (none: every
// coordinate is the root's).
FactorPlan plan_factorization(const std::vector<std::vector<bool>>& nz, const std::vector<bool>& has_h,
                              const std::vector<Lanes>& lanes);

}  // namespace ttgen
