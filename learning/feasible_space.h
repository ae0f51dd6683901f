// The feasible weight space F = {w in R^d | l <= w <= u, A w <= b} (paper eq. 3), held as a GLPK
// linear program: one column per constraint weight w_k with bounds [l_k, u_k], one row per learned
// half-space a . w <= b (eq. 2). It answers the questions the learner asks of F: is it empty, which
// vertex minimises or maximises a linear objective, which vertices are adjacent to a vertex (one simplex
// pivot away, through glp_eval_tab_col and glp_prim_rtest), and does a weight lie in it.
//
// Numerics. Penalty upper bounds are the sum of all edge times (about 1e5 s on the facility) while
// reward bounds are about one edge time (1 s), so the LP is badly scaled: it is scaled with
// glp_scale_prob after every change, and every tolerance is relative to the bounds: a weight w_k is
// within its bounds if l_k - tau_k <= w_k <= u_k + tau_k with tau_k = kRelTol * (1 + max(|l_k|, |u_k|)),
// and a row holds if a . w - b <= kRelTol * (1 + |b| + sum_k |a_k| max(|l_k|, |u_k|)). Vertex
// coordinates within tau_k of a bound are snapped onto it, so corners read exactly 0, l_k or u_k.
//
// Determinism. Every LP is solved from GLPK's standard basis, never warm-started from an earlier
// solve, so the vertex returned is a function of (bounds, rows, objective) alone, whatever was asked
// before and whichever thread asks.
//
// Threads. GLPK keeps its memory in a per-thread environment, so a FeasibleSpace and its GLPK problem
// belong to the thread that created it. Copying one rebuilds the problem in the copying thread; that is
// how parallel workers get their own (see learning/query_selection.h). Call release_thread_lp_memory()
// at the end of a worker thread that used GLPK.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "planner/weights.h"

namespace aplnav::learning {

// Relative tolerance of all feasibility decisions (see the file comment).
inline constexpr double kRelTol = 1e-7;

// The relative margins of the strict final LP (maximize_strict), tried largest first: a row a . w <= b
// is held as a . w <= b - margin * row_scale(h).
inline constexpr double kStrictMargins[] = {1e-6, 1e-7, 1e-8, 1e-9};
// The slack a row must keep at the strict LP's vertex, relative to its scale, for the planner's exact
// costs to honour it strictly: far above what rounding b (a difference of two path times), a . w and
// the planner's quantisation of tiny weights (2^-61 s each) can take away.
inline constexpr double kStrictSlack = 1e-12;

// A half-space a . w <= b over the weights (eq. 2 gives one per answer).
struct HalfSpace {
  Eigen::VectorXd a;
  double b = 0.0;
};

// Simplex status of one LP variable (GLPK's GLP_BS, GLP_NL, GLP_NU, GLP_NF, GLP_NS).
using VarStatus = signed char;

// A vertex of F together with a simplex basis that defines it. The basis lists the status of every row
// (learned half-space, in order) and every column (weight). A vertex found when F had fewer rows stays
// usable: rows added later are taken as basic.
struct Vertex {
  planner::Weights w;
  std::vector<VarStatus> row_stat;
  std::vector<VarStatus> col_stat;
};

// The result of maximize_strict.
struct StrictMaximum {
  Vertex vertex;
  double margin = 0.0;           // the relative margin it holds every kept row by (kStrictMargins)
  std::vector<int> not_strict;   // rows of F it could not hold strictly (ascending), normally none
};

class FeasibleSpace {
 public:
  // The box l <= w <= u without learned rows.
  // @throws InputError if the sizes differ, a bound is not finite, or l_k > u_k.
  FeasibleSpace(planner::Weights lower, planner::Weights upper);
  // The box with rows, e.g. to rebuild F in another thread. Rows are taken as they are: the caller
  // vouches that they intersect the box (add() checks it).
  FeasibleSpace(planner::Weights lower, planner::Weights upper, std::vector<HalfSpace> rows);
  FeasibleSpace(const FeasibleSpace& other);
  FeasibleSpace& operator=(const FeasibleSpace& other);
  FeasibleSpace(FeasibleSpace&& other) noexcept;
  FeasibleSpace& operator=(FeasibleSpace&& other) noexcept;
  ~FeasibleSpace();

  int dim() const { return static_cast<int>(lower_.size()); }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  const planner::Weights& lower() const { return lower_; }
  const planner::Weights& upper() const { return upper_; }
  const std::vector<HalfSpace>& rows() const { return rows_; }

  // Adds the half-space if F stays non-empty with it and returns true; otherwise leaves F unchanged
  // and returns false (the caller decides what an inconsistent answer means).
  // @throws InternalError if h.a has the wrong size or a non-finite entry.
  bool add(const HalfSpace& h);
  // True if F with h added would be non-empty; F itself is left unchanged.
  bool admits(const HalfSpace& h);
  // True if some weight in the box holds every row and h strictly, by the smallest strict margin
  // (kStrictMargins): h can join F without pinning F to a hyperplane on which two answers' paths tie.
  // F itself is left unchanged.
  bool admits_strictly(const HalfSpace& h) const;

  // True if w satisfies the bounds and every row within the tolerances of the file comment.
  bool contains(const planner::Weights& w) const;
  // The largest violation of a bound or row by w, each divided by its tolerance (<= 1: contained).
  double violation(const planner::Weights& w) const;

  // The vertex of F minimising (maximising) c . w; nullopt only if the LP solver fails, since F is
  // never empty (add() keeps it so) and always bounded.
  std::optional<Vertex> minimize(const Eigen::VectorXd& c);
  std::optional<Vertex> maximize(const Eigen::VectorXd& c);

  // The vertices adjacent to v: for each non-basic variable that can move, one pivot (the leaving
  // variable from glp_prim_rtest on the tableau column from glp_eval_tab_col), or, if the entering
  // variable reaches its own opposite bound first, that bound flipped. Pivots that do not move
  // (degenerate vertices) are followed, up to `max_degenerate_bases` bases at the same point, so that
  // neighbours behind them are found too. Distinct points only, in a fixed order; v itself excluded.
  // Returns nothing if v's basis is not a feasible basis of the current F.
  std::vector<Vertex> adjacent(const Vertex& v, int max_degenerate_bases = 64);

  // A vertex of F to start a search from, near `hint`: the hint itself if its basis still defines a
  // feasible vertex at the same point; else the vertex of F furthest from the box centre in the
  // direction of hint (objective: maximise sum_k (hint_k - m_k) / r_k^2 * w_k with m_k, r_k the
  // centre and half-width of [l_k, u_k]).
  std::optional<Vertex> vertex_near(const Vertex& hint);

  // The corner of the box at w (each w_k at l_k or u_k, within tolerance) as a vertex with its basis.
  // @throws InternalError if w is not a box corner.
  Vertex box_corner(const planner::Weights& w) const;

  // The vertex maximising c . w over F with every row held strictly, for the final specification: each
  // answer's preferred path must then cost strictly less than the rejected one, exactly, in the planner
  // (planner/search.h), and so stay preferred over it; a point on a row's hyperplane, where argmax 1.w
  // over F usually lies, would leave that to the tie rule. The rows are tightened by a margin
  // (kStrictMargins, largest first, relative to row_scale) and the vertex is kept only if every row
  // keeps a slack of kStrictSlack * row_scale in double arithmetic (long double sums). If no margin
  // gives such a vertex (F thinner than the margins, e.g. answers that pin the weights to a
  // hyperplane), the rows are taken one by one at the smallest margin, each kept if the tightened space
  // stays non-empty and verified, and the others listed in not_strict. nullopt only if the LP fails.
  std::optional<StrictMaximum> maximize_strict(const Eigen::VectorXd& c) const;
  // The scale a row's tolerance and margin are relative to: 1 + |b| + sum_k |a_k| max(|l_k|, |u_k|).
  double row_scale(const HalfSpace& h) const;

  // True if a and b are the same point within the bound tolerances.
  bool same_point(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;

 private:
  void build();
  void rescale();
  std::optional<Vertex> solve(const Eigen::VectorXd& c, bool maximise);
  // Sets the LP's basis from v (rows beyond v's taken basic) and factorises; true if primal feasible.
  bool load_basis(const Vertex& v);
  Vertex read_vertex();
  void snap(Eigen::VectorXd& w) const;
  double bound_tol(int k) const;
  double row_tol(const HalfSpace& h) const;

  struct LpDeleter {
    void operator()(void* p) const;
  };
  planner::Weights lower_;
  planner::Weights upper_;
  std::vector<HalfSpace> rows_;
  std::unique_ptr<void, LpDeleter> lp_;  // glp_prob*, owned by the creating thread
  // whether vertices snap onto bounds within tolerance (else only clamp into the box); off for the
  // strict LPs, whose margins are smaller than the snapping distance
  bool snap_ = true;
};

// Frees GLPK's per-thread environment; call as the last GLPK action of a worker thread, after every
// FeasibleSpace of that thread is destroyed.
void release_thread_lp_memory();

}  // namespace aplnav::learning
