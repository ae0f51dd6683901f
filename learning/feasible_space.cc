// The feasible weight space as a GLPK linear program (see feasible_space.h).
#include "learning/feasible_space.h"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "worlds/errors.h"

namespace aplnav::learning {
namespace {

// Entries of a tableau column smaller than this are not pivots (glp_prim_rtest's eps).
constexpr double kPivotEps = 1e-9;

glp_prob* as_lp(void* p) { return static_cast<glp_prob*>(p); }

// A basis as a string of statuses, to tell bases apart in the degenerate search.
std::string basis_key(const std::vector<VarStatus>& rows, const std::vector<VarStatus>& cols) {
  std::string key;
  key.reserve(rows.size() + cols.size());
  for (const VarStatus s : rows) key.push_back(static_cast<char>(s));
  for (const VarStatus s : cols) key.push_back(static_cast<char>(s));
  return key;
}

}  // namespace

void FeasibleSpace::LpDeleter::operator()(void* p) const {
  if (p) glp_delete_prob(as_lp(p));
}

void release_thread_lp_memory() { glp_free_env(); }

FeasibleSpace::FeasibleSpace(planner::Weights lower, planner::Weights upper)
    : FeasibleSpace(std::move(lower), std::move(upper), {}) {}

FeasibleSpace::FeasibleSpace(planner::Weights lower, planner::Weights upper, std::vector<HalfSpace> rows)
    : lower_(std::move(lower)), upper_(std::move(upper)), rows_(std::move(rows)) {
  // validate the box
  if (lower_.size() != upper_.size())
    throw InputError("feasible space: " + std::to_string(lower_.size()) + " lower bounds but " +
                     std::to_string(upper_.size()) + " upper bounds; give one of each per constraint");
  for (int k = 0; k < dim(); ++k) {
    if (!std::isfinite(lower_[k]) || !std::isfinite(upper_[k]) || lower_[k] > upper_[k])
      throw InputError("feasible space: constraint " + std::to_string(k) + " has bounds [" +
                       std::to_string(lower_[k]) + ", " + std::to_string(upper_[k]) +
                       "]; bounds must be finite with lower <= upper");
  }
  for (const HalfSpace& h : rows_) {
    if (h.a.size() != dim()) APLNAV_FAIL("feasible space: half-space of the wrong size");
  }
  build();
}

FeasibleSpace::FeasibleSpace(const FeasibleSpace& other)
    : lower_(other.lower_), upper_(other.upper_), rows_(other.rows_) {
  build();
}

FeasibleSpace& FeasibleSpace::operator=(const FeasibleSpace& other) {
  if (this != &other) {
    lower_ = other.lower_;
    upper_ = other.upper_;
    rows_ = other.rows_;
    build();
  }
  return *this;
}

FeasibleSpace::FeasibleSpace(FeasibleSpace&& other) noexcept = default;
FeasibleSpace& FeasibleSpace::operator=(FeasibleSpace&& other) noexcept = default;
FeasibleSpace::~FeasibleSpace() = default;

void FeasibleSpace::build() {
  // a fresh problem in this thread, silent
  glp_term_out(GLP_OFF);
  lp_.reset(glp_create_prob());
  glp_prob* lp = as_lp(lp_.get());
  glp_set_obj_dir(lp, GLP_MIN);

  // one column per weight with its bounds
  if (dim() > 0) glp_add_cols(lp, dim());
  for (int k = 0; k < dim(); ++k) {
    const int type = lower_[k] == upper_[k] ? GLP_FX : GLP_DB;
    glp_set_col_bnds(lp, k + 1, type, lower_[k], upper_[k]);
  }

  // one row per half-space
  std::vector<int> ind(static_cast<std::size_t>(dim()) + 1);
  std::vector<double> val(static_cast<std::size_t>(dim()) + 1);
  for (const HalfSpace& h : rows_) {
    const int i = glp_add_rows(lp, 1);
    int len = 0;
    for (int k = 0; k < dim(); ++k) {
      if (h.a[k] == 0.0) continue;
      ++len;
      ind[static_cast<std::size_t>(len)] = k + 1;
      val[static_cast<std::size_t>(len)] = h.a[k];
    }
    glp_set_mat_row(lp, i, len, ind.data(), val.data());
    glp_set_row_bnds(lp, i, GLP_UP, 0.0, len == 0 ? std::max(h.b, 0.0) : h.b);
  }
  rescale();
}

void FeasibleSpace::rescale() {
  glp_prob* lp = as_lp(lp_.get());
  if (dim() > 0 && num_rows() > 0) glp_scale_prob(lp, GLP_SF_AUTO);
}

double FeasibleSpace::bound_tol(int k) const {
  return kRelTol * (1.0 + std::max(std::abs(lower_[k]), std::abs(upper_[k])));
}

double FeasibleSpace::row_scale(const HalfSpace& h) const {
  double scale = 1.0 + std::abs(h.b);
  for (int k = 0; k < dim(); ++k) scale += std::abs(h.a[k]) * std::max(std::abs(lower_[k]), std::abs(upper_[k]));
  return scale;
}

double FeasibleSpace::row_tol(const HalfSpace& h) const { return kRelTol * row_scale(h); }

bool FeasibleSpace::admits_strictly(const HalfSpace& h) const {
  APLNAV_DEMAND(h.a.size() == dim());
  const double margin = kStrictMargins[std::size(kStrictMargins) - 1];
  std::vector<HalfSpace> rows = rows_;
  rows.push_back(h);
  for (HalfSpace& r : rows) r.b -= margin * row_scale(r);
  FeasibleSpace strict(lower_, upper_, rows);
  strict.snap_ = false;
  return strict.minimize(Eigen::VectorXd::Zero(dim())).has_value();
}

std::optional<StrictMaximum> FeasibleSpace::maximize_strict(const Eigen::VectorXd& c) const {
  APLNAV_DEMAND(c.size() == dim());
  if (dim() == 0) return StrictMaximum{};
  // whether w keeps every listed row's slack
  auto slack_kept = [&](const planner::Weights& w, const HalfSpace& h) {
    long double lhs = 0.0L;
    for (int k = 0; k < dim(); ++k) lhs += static_cast<long double>(h.a[k]) * static_cast<long double>(w[k]);
    return lhs - static_cast<long double>(h.b) <= -static_cast<long double>(kStrictSlack * row_scale(h));
  };
  auto tightened = [&](const HalfSpace& h, double margin) {
    HalfSpace t = h;
    t.b -= margin * row_scale(h);
    return t;
  };

  // all rows, at each margin
  for (const double margin : kStrictMargins) {
    std::vector<HalfSpace> rows;
    for (const HalfSpace& h : rows_) rows.push_back(tightened(h, margin));
    FeasibleSpace strict(lower_, upper_, rows);
    strict.snap_ = false;
    std::optional<Vertex> v = strict.maximize(c);
    if (!v) continue;
    bool all = true;
    for (const HalfSpace& h : rows_) all = all && slack_kept(v->w, h);
    if (all) return StrictMaximum{std::move(*v), margin, {}};
  }

  // row by row at the smallest margin: a row that would empty the tightened space, or that the vertex
  // does not hold strictly, is not kept
  const double margin = kStrictMargins[std::size(kStrictMargins) - 1];
  FeasibleSpace strict(lower_, upper_);
  strict.snap_ = false;
  std::vector<int> kept;
  for (int i = 0; i < num_rows(); ++i) {
    if (strict.add(tightened(rows_[static_cast<std::size_t>(i)], margin))) kept.push_back(i);
  }
  std::optional<Vertex> v = strict.maximize(c);
  if (!v) return std::nullopt;
  StrictMaximum out{std::move(*v), margin, {}};
  std::size_t j = 0;
  for (int i = 0; i < num_rows(); ++i) {
    const bool in = j < kept.size() && kept[j] == i;
    j += in;
    if (!in || !slack_kept(out.vertex.w, rows_[static_cast<std::size_t>(i)])) out.not_strict.push_back(i);
  }
  return out;
}

double FeasibleSpace::violation(const planner::Weights& w) const {
  APLNAV_DEMAND(w.size() == dim());
  double worst = 0.0;
  for (int k = 0; k < dim(); ++k) {
    const double excess = std::max(lower_[k] - w[k], w[k] - upper_[k]);
    worst = std::max(worst, excess / bound_tol(k));
  }
  for (const HalfSpace& h : rows_) worst = std::max(worst, (h.a.dot(w) - h.b) / row_tol(h));
  return worst;
}

bool FeasibleSpace::contains(const planner::Weights& w) const { return violation(w) <= 1.0; }

bool FeasibleSpace::same_point(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  if (a.size() != dim() || b.size() != dim()) return false;
  for (int k = 0; k < dim(); ++k) {
    if (std::abs(a[k] - b[k]) > bound_tol(k)) return false;
  }
  return true;
}

void FeasibleSpace::snap(Eigen::VectorXd& w) const {
  for (int k = 0; k < dim(); ++k) {
    if (std::abs(w[k] - lower_[k]) <= bound_tol(k) || w[k] < lower_[k]) w[k] = lower_[k];
    else if (std::abs(w[k] - upper_[k]) <= bound_tol(k) || w[k] > upper_[k]) w[k] = upper_[k];
  }
}

Vertex FeasibleSpace::read_vertex() {
  glp_prob* lp = as_lp(lp_.get());
  Vertex v;
  v.w.resize(dim());
  v.col_stat.resize(static_cast<std::size_t>(dim()));
  v.row_stat.resize(static_cast<std::size_t>(num_rows()));
  for (int k = 0; k < dim(); ++k) {
    v.w[k] = glp_get_col_prim(lp, k + 1);
    v.col_stat[static_cast<std::size_t>(k)] = static_cast<VarStatus>(glp_get_col_stat(lp, k + 1));
  }
  for (int i = 0; i < num_rows(); ++i)
    v.row_stat[static_cast<std::size_t>(i)] = static_cast<VarStatus>(glp_get_row_stat(lp, i + 1));
  if (snap_) {
    snap(v.w);
  } else {
    for (int k = 0; k < dim(); ++k) v.w[k] = std::min(std::max(v.w[k], lower_[k]), upper_[k]);
  }
  return v;
}

std::optional<Vertex> FeasibleSpace::solve(const Eigen::VectorXd& c, bool maximise) {
  APLNAV_DEMAND(c.size() == dim());
  if (dim() == 0) return Vertex{};
  glp_prob* lp = as_lp(lp_.get());

  // objective, from the standard basis (see the file comment on determinism)
  for (int k = 0; k < dim(); ++k) glp_set_obj_coef(lp, k + 1, c[k]);
  glp_set_obj_dir(lp, maximise ? GLP_MAX : GLP_MIN);
  glp_std_basis(lp);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  int ret = glp_simplex(lp, &parm);

  // a numerically troubled basis: start again from an advanced basis, then exactly
  if (ret != 0) {
    glp_adv_basis(lp, 0);
    ret = glp_simplex(lp, &parm);
  }
  if (ret != 0) {
    glp_std_basis(lp);
    ret = glp_exact(lp, &parm);
  }
  if (ret != 0 || glp_get_status(lp) != GLP_OPT) return std::nullopt;
  return read_vertex();
}

std::optional<Vertex> FeasibleSpace::minimize(const Eigen::VectorXd& c) { return solve(c, false); }
std::optional<Vertex> FeasibleSpace::maximize(const Eigen::VectorXd& c) { return solve(c, true); }

bool FeasibleSpace::admits(const HalfSpace& h) {
  if (h.a.size() != dim()) APLNAV_FAIL("feasible space: half-space of the wrong size");
  for (int k = 0; k < dim(); ++k) {
    if (!std::isfinite(h.a[k])) APLNAV_FAIL("feasible space: non-finite half-space");
  }
  if (!std::isfinite(h.b)) APLNAV_FAIL("feasible space: non-finite half-space");

  // a row without weights holds or fails on its own
  if (h.a.isZero(0.0)) return h.b >= -row_tol(h);

  // add, test, take away again
  rows_.push_back(h);
  build();
  const bool feasible = solve(Eigen::VectorXd::Zero(dim()), false).has_value();
  rows_.pop_back();
  build();
  return feasible;
}

bool FeasibleSpace::add(const HalfSpace& h) {
  if (!admits(h)) return false;
  rows_.push_back(h);
  build();
  return true;
}

bool FeasibleSpace::load_basis(const Vertex& v) {
  if (dim() == 0) return false;
  if (v.col_stat.size() != static_cast<std::size_t>(dim()) || v.row_stat.size() > rows_.size()) return false;
  glp_prob* lp = as_lp(lp_.get());

  // statuses, rows beyond the vertex's basic
  int basic = 0;
  for (int i = 0; i < num_rows(); ++i) {
    const int s = static_cast<std::size_t>(i) < v.row_stat.size() ? v.row_stat[static_cast<std::size_t>(i)] : GLP_BS;
    basic += s == GLP_BS;
    glp_set_row_stat(lp, i + 1, s);
  }
  for (int k = 0; k < dim(); ++k) {
    const int s = v.col_stat[static_cast<std::size_t>(k)];
    basic += s == GLP_BS;
    glp_set_col_stat(lp, k + 1, s);
  }
  if (basic != num_rows()) return false;

  // factorise and compute the basic solution
  if (glp_warm_up(lp) != 0) return false;
  return glp_get_prim_stat(lp) == GLP_FEAS;
}

std::vector<Vertex> FeasibleSpace::adjacent(const Vertex& v, int max_degenerate_bases) {
  std::vector<Vertex> out;
  if (!load_basis(v)) return out;
  glp_prob* lp = as_lp(lp_.get());
  const int m = num_rows();
  const int n = dim();
  const Eigen::VectorXd origin = read_vertex().w;

  std::vector<int> ind(static_cast<std::size_t>(m) + 1);
  std::vector<double> val(static_cast<std::size_t>(m) + 1);
  std::deque<Vertex> bases;  // bases at the origin point still to expand
  std::set<std::string> seen;
  {
    Vertex start = read_vertex();
    seen.insert(basis_key(start.row_stat, start.col_stat));
    bases.push_back(std::move(start));
  }
  int expanded = 0;
  while (!bases.empty() && expanded < max_degenerate_bases) {
    const Vertex base = std::move(bases.front());
    bases.pop_front();
    if (expanded > 0 && !load_basis(base)) continue;
    ++expanded;

    // every non-basic variable j (1..m rows, m+1..m+n columns) that can move
    for (int j = 1; j <= m + n; ++j) {
      const bool is_row = j <= m;
      const int stat = is_row ? glp_get_row_stat(lp, j) : glp_get_col_stat(lp, j - m);
      if (stat == GLP_BS || stat == GLP_NS) continue;
      const int dirs[2] = {stat == GLP_NU ? -1 : +1, stat == GLP_NF ? -1 : 0};
      for (const int dir : dirs) {
        if (dir == 0) continue;

        // tableau column of j and the basic variable that blocks it first
        const int len = glp_eval_tab_col(lp, j, ind.data(), val.data());
        const int piv = len > 0 ? glp_prim_rtest(lp, len, ind.data(), val.data(), dir, kPivotEps) : 0;
        double block = std::numeric_limits<double>::infinity();
        int leave_stat = GLP_BS;
        if (piv > 0) {
          const int k = ind[static_cast<std::size_t>(piv)];
          const double alfa = dir * val[static_cast<std::size_t>(piv)];
          const bool k_row = k <= m;
          const double beta = k_row ? glp_get_row_prim(lp, k) : glp_get_col_prim(lp, k - m);
          const double lb = k_row ? glp_get_row_lb(lp, k) : glp_get_col_lb(lp, k - m);
          const double ub = k_row ? glp_get_row_ub(lp, k) : glp_get_col_ub(lp, k - m);
          const int type = k_row ? glp_get_row_type(lp, k) : glp_get_col_type(lp, k - m);
          block = std::max(0.0, alfa > 0 ? (ub - beta) / alfa : (lb - beta) / alfa);
          leave_stat = type == GLP_FX ? GLP_NS : (alfa > 0 ? GLP_NU : GLP_NL);
        }
        // the entering variable's own range (rows of type a.w <= b have none)
        const double own = is_row ? std::numeric_limits<double>::infinity()
                                  : upper_[j - m - 1] - lower_[j - m - 1];
        if (!std::isfinite(block) && !std::isfinite(own)) continue;  // unbounded: not in a box

        // the neighbour's basis and point
        Vertex next = base;
        double step = 0.0;
        auto& j_stat = is_row ? next.row_stat[static_cast<std::size_t>(j - 1)]
                              : next.col_stat[static_cast<std::size_t>(j - m - 1)];
        if (own <= block) {
          step = own;
          j_stat = static_cast<VarStatus>(stat == GLP_NL ? GLP_NU : GLP_NL);
        } else {
          step = block;
          const int k = ind[static_cast<std::size_t>(piv)];
          j_stat = GLP_BS;
          auto& k_stat = k <= m ? next.row_stat[static_cast<std::size_t>(k - 1)]
                                : next.col_stat[static_cast<std::size_t>(k - m - 1)];
          k_stat = static_cast<VarStatus>(leave_stat);
        }
        next.w = base.w;
        for (int t = 1; t <= len; ++t) {
          const int k = ind[static_cast<std::size_t>(t)];
          if (k > m) next.w[k - m - 1] += dir * step * val[static_cast<std::size_t>(t)];
        }
        if (!is_row) next.w[j - m - 1] += dir * step;
        snap(next.w);

        // a pivot that does not move: another basis of this point, expanded later
        if (same_point(next.w, origin)) {
          next.w = origin;
          if (seen.insert(basis_key(next.row_stat, next.col_stat)).second) bases.push_back(std::move(next));
          continue;
        }
        const bool known = std::any_of(out.begin(), out.end(),
                                       [&](const Vertex& o) { return same_point(o.w, next.w); });
        if (!known) out.push_back(std::move(next));
      }
    }
  }
  return out;
}

Vertex FeasibleSpace::box_corner(const planner::Weights& w) const {
  if (w.size() != dim()) APLNAV_FAIL("feasible space: box corner of the wrong size");
  Vertex v;
  v.w = w;
  v.col_stat.resize(static_cast<std::size_t>(dim()));
  v.row_stat.assign(rows_.size(), static_cast<VarStatus>(GLP_BS));
  for (int k = 0; k < dim(); ++k) {
    VarStatus s = 0;
    if (lower_[k] == upper_[k]) s = GLP_NS;
    else if (std::abs(w[k] - lower_[k]) <= bound_tol(k)) s = GLP_NL;
    else if (std::abs(w[k] - upper_[k]) <= bound_tol(k)) s = GLP_NU;
    else APLNAV_FAIL("feasible space: weight " + std::to_string(k) + " is not at a bound");
    v.col_stat[static_cast<std::size_t>(k)] = s;
  }
  if (snap_) {
    snap(v.w);
  } else {
    for (int k = 0; k < dim(); ++k) v.w[k] = std::min(std::max(v.w[k], lower_[k]), upper_[k]);
  }
  return v;
}

std::optional<Vertex> FeasibleSpace::vertex_near(const Vertex& hint) {
  if (dim() == 0) return std::nullopt;
  // the hint's own basis, if it still gives the hint's point
  if (hint.w.size() == dim() && load_basis(hint)) {
    Vertex v = read_vertex();
    if (same_point(v.w, hint.w)) return v;
  }
  // else the vertex furthest towards the hint from the box centre
  Eigen::VectorXd c = Eigen::VectorXd::Zero(dim());
  for (int k = 0; k < dim(); ++k) {
    const double half = 0.5 * (upper_[k] - lower_[k]);
    if (half <= 0.0 || hint.w.size() != dim()) continue;
    c[k] = (hint.w[k] - 0.5 * (upper_[k] + lower_[k])) / (half * half);
  }
  return maximize(c);
}

}  // namespace aplnav::learning
