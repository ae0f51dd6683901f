// Simulated study participants (paper sections 4.2, 5.2): a rule set drawn on any world with the
// spread of Table 1, and hidden weights w* for the simulated user.
//
// Rule counts. Table 1 gives 10-38 traffic rules per participant (mean 21), roads 0-40 (mean 15),
// avoid zones 1-9 (mean 4) and speed zones 0-19 (mean 8). Its per-type means add up to 27, not 21
// (its road column seems to count something other than rules), so the generator keeps the spread of
// the total and splits it: the total T is uniform on 10..38 with probability 0.3 and on 10..28
// otherwise (mean about 20.5); avoid zones are uniform on 1..min(9, T - 1) with probability 0.5 and on
// 1..min(5, T - 1) otherwise (mean about 4); speed zones uniform on 0..min(19, T - avoid); the rest
// are roads (at most 40 by construction), each one-way or two-way with probability 1/2.
//
// Geometry, in map coordinates, rectangles only, all inside the map. Roads are drawn as a traffic
// system, because what makes a specification demanding is how its roads channel traffic: a road edge
// costs the initial specification about 1% of its time (its reward is at l = -(1 - eps) t_min), so
// initial paths detour to ride a connected network of long roads, and one-way roads make traffic
// against them go round (the facility's typical.yaml, such a network, has an initial task time ratio
// of 2.08 from its roads alone; each of its roads alone adds 2-12%).
//  - a road starts at an end of an earlier road with probability 0.7 (turning there with probability
//    0.6, else going on along the same axis): people extend their network; otherwise its seed point
//    lies in a corridor (high pedestrian traffic) or storage area (probability 0.5, along the area's
//    long side), within 6 m of a task endpoint's point of interest (0.3), or anywhere free (0.2);
//  - it spans the whole free run of its centre line, up to 80 m (people draw a road along a whole
//    corridor or aisle, not a piece of it; a free run shorter than 6 m is redrawn), 1.6-2.6 m wide
//    (one-way) or 3.0-4.2 m (two-way);
//  - at most 25% of its area may lie in earlier roads (people draw a road where there is none yet; after
//    150 of 200 attempts this is dropped so that every road is drawn);
//  - 80% of participants give all their one-way roads one sense of rotation around the map's centre
//    (counter-clockwise or clockwise with probability 1/2; `circulation`), the others either direction
//    at random per road; two-way roads have right-hand lanes (planner/constraints.h).
//  - avoid zones cover 50-100% of each side of a pedestrian, work or break area;
//  - speed zones cover an area where people work or robots stop (loading dock, work area, pedestrian
//    corridor, storage, the assembly line's infeed and outfeed, parking), grown by 0-3 m on each side
//    (or 50-100% of each side of that, with probability 1/2), factor 0.5.
// Measured on the facility with 31 participants (`aplnav study --participants 31 --no-global`, seeds
// 1, 2, 3): initial task time ratio mean 1.79, 1.79, 1.81 with SD 0.36, 0.31, 0.36, entropy ratio
// 0.83, 0.83, 0.80 (the paper: 1.81, SD 0.43, entropy ratio 0.881; the generator before the road
// network: 1.37, SD 0.13, entropy ratio 0.916). What each part adds (mean over the three seeds,
// 1.80 with all): without joining earlier roads 1.68, with roads of at most 35 m 1.55, without the
// overlap limit 1.72, without seeds near endpoints 1.73, without circulation 1.77. Widening roads
// across their corridors (tried) gave 1.79 too, but at an entropy ratio of 0.70.
//
// Hidden weights (seconds per edge): each participant has a strictness s = 10^U(-0.6, 0.6); a penalty
// constraint's weight is s * 10^U(log10 0.05, log10 20) (log-uniform over 0.05-20 s per edge before
// the strictness), a reward's is f * l_k with f = U(0.05, 0.95) (between no and almost the largest
// reward); every weight is clamped into [l_k, u_k], so w* lies in the initial F.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/weights.h"

#include "learning/problem.h"
#include "worlds/world.h"

namespace aplnav::learning {

struct Participant {
  int index = 0;
  std::uint64_t seed = 0;
  int one_way_roads = 0;
  int two_way_roads = 0;
  int avoid_zones = 0;
  int speed_zones = 0;
  double strictness = 1.0;  // s, the factor on penalty weights
  int circulation = 0;      // +1 / -1: one-way roads run counter-clockwise / clockwise; 0: at random
  std::string rules_yaml;   // the rule set in rules.yaml form (worlds/rules.h)

  int roads() const { return one_way_roads + two_way_roads; }
  int rules() const { return roads() + avoid_zones + speed_zones; }
};

// Draws participant `index` of a study on `world` from `seed` (as described above).
// @throws InputError if the world has no traversable space to draw on.
Participant generate_participant(const World& world, std::uint64_t seed, int index);

// Draws w* for a participant's constraints (as described above) from `seed`: the hidden weights of the
// linear users (sim, noisy), per edge.
planner::Weights draw_hidden_weights(const std::vector<ConstraintInfo>& constraints, double strictness,
                                    std::uint64_t seed);

// The hidden importances of the rule-level users (rule, threshold, lexicographic; learning/users.h),
// which depend on a rule's kind and on how many rules the participant drew. With n the number of rules
// that have constraints and, per rule r, Z_r standard normal and U_r uniform on [0, 1):
//   care    c(n) = (n_ref / n)^gamma: a participant's attention spread over their rules, so that the
//           more rules someone draws the less each one matters to them on average (total care grows
//           as n^(1 - gamma));
//   spread  sigma(n) = sigma_few + (sigma_many - sigma_few) clamp((n - n_few) / (n_many - n_few), 0, 1):
//           who draws many rules mixes essential ones with incidental ones (the paper's section 5.3,
//           after Wilde et al. 2018: low-trust users with many rules of drastically varying importance);
//   penalty constraints of rule r: I_r = s c(n) base(kind) exp(sigma(n) Z_r) seconds per violation,
//           the same for all of the rule's penalty constraints (s the participant's strictness);
//   reward constraints of rule r: f_r l_k seconds per edge with f_r = c(n) (f_lo + (f_hi - f_lo) U_r):
//           a share of the learner's largest reward, above 1 (outside the learner's bounds: the road is
//           worth more to the participant than the learner can express) for some participants with
//           few rules.
// Weights are kept as drawn, inside the learner's bounds or not.
struct ImportanceModel {
  double base_avoid_s = 60.0;  // base(avoid) [s per violation]
  double base_speed_s = 20.0;  // base(speed_limit)
  double base_road_s = 30.0;   // base(one_way_road, two_way_road): driving against the direction of travel
  double base_other_s = 30.0;  // a rule of unknown kind
  double n_ref = 21.0;         // the paper's median number of rules (Table 1)
  double gamma = 0.5;
  double sigma_few = 0.4, sigma_many = 1.2;  // at n_few and n_many rules
  double n_few = 10.0, n_many = 38.0;        // the paper's fewest and most rules (Table 1)
  double f_lo = 0.2, f_hi = 0.9;
};

// Draws the rule-level users' w* (as described above) from `seed`: one normal and one uniform per
// rule, in the order of the rules' first constraints.
planner::Weights draw_rule_importances(const std::vector<ConstraintInfo>& constraints, double strictness,
                                      std::uint64_t seed);
planner::Weights draw_rule_importances(const std::vector<ConstraintInfo>& constraints, double strictness,
                                      std::uint64_t seed, const ImportanceModel& model);

}  // namespace aplnav::learning
