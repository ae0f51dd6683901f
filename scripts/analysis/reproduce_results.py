#!/usr/bin/python3
"""An example analysis of an `aplnav study export`: the results table (results.txt) from participants.csv.

    /usr/bin/python3 scripts/analysis/reproduce_results.py EXPORT [--condition NAME] [--check]

reads EXPORT/participants.csv (or EXPORT/conditions/NAME/participants.csv) with the types of its
codebook and prints the table of results.txt beside it, computed here with pandas and SciPy rather
than by aplnav: the acceptance of alternatives (H1a), the metrics' paired one-sided t-tests, F-tests
and change correlations (H1b), the Pitman-Morgan test with the permutation null of the change
correlation, and the baselines with the Wilcoxon signed-rank test. With --check it compares its table
with the export's results.txt line by line and exits 1 at the first difference.

The conventions are aplnav's (learning/stats.h): a statistic undefined for the data (fewer values than
it needs, a sample without spread) is n/a; the signed-rank test drops zero differences and is exact
up to 25 ranks; the permutation null enumerates all pairings when there are at most 10000 and else
draws 10000 with the same generator as aplnav (std::mt19937_64 seeded with 1, implemented below), so
that its figures agree too. Python 3 with Debian's python3-pandas and python3-scipy.
"""

import argparse
import itertools
import math
import os
import sys

from scipy import stats

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import aplnav_export  # noqa: E402

NAN = float("nan")


# ---- aplnav's number formatting ----------------------------------------------------------------

def fmt(format, v):
    return format % v if math.isfinite(v) else "n/a"


def p_value(p):
    if not math.isfinite(p):
        return "n/a"
    return "< 0.001" if p < 0.001 else fmt("%.3f", p)


def pad(s, width):
    return s.ljust(width)


# ---- statistics, as learning/stats.h defines them ---------------------------------------------

def total(x):
    s = 0.0
    for v in x:
        s += v
    return s


def mean_of(x):
    return total(x) / len(x) if x else NAN


def variance_of(x):
    if len(x) < 2:
        return NAN
    m = mean_of(x)
    return total((v - m) * (v - m) for v in x) / (len(x) - 1)


def has_spread(x):
    if len(x) < 2:
        return False
    lo, hi = min(x), max(x)
    return hi - lo > 1e-12 * max(1.0, abs(lo), abs(hi))


class Summary:
    def __init__(self, x):
        self.n = len(x)
        if not x:
            self.mean = self.sd = self.min = self.max = self.median = NAN
            return
        self.mean = mean_of(x)
        self.sd = math.sqrt(variance_of(x)) if len(x) >= 2 else NAN
        s = sorted(x)
        self.min, self.max = s[0], s[-1]
        h = len(s) // 2
        self.median = s[h] if len(s) % 2 else 0.5 * (s[h - 1] + s[h])


def differences(before, after):
    return [a - b for b, a in zip(before, after)]


def paired_t_test(before, after, tail):
    d = differences(before, after)
    n = len(d)
    sd = math.sqrt(variance_of(d)) if n >= 2 else NAN
    if n < 2 or not sd > 0.0 or not has_spread(d):
        return NAN, NAN
    t = mean_of(d) / (sd / math.sqrt(n))
    p = stats.t.cdf(t, n - 1) if tail == "less" else stats.t.sf(t, n - 1)
    return t, p


def f_test(a, b):
    va, vb = variance_of(a), variance_of(b)
    if not has_spread(a) or not has_spread(b) or not va > 0.0 or not vb > 0.0:
        return NAN, NAN
    f = va / vb
    lower = stats.f.cdf(f, len(a) - 1, len(b) - 1)
    return f, min(1.0, 2.0 * min(lower, 1.0 - lower))


def correlation_p(r, n):
    if n < 3 or not math.isfinite(r):
        return NAN
    if abs(r) >= 1.0:
        return 0.0
    df = n - 2.0
    t = r * math.sqrt(df / (1.0 - r * r))
    return 2.0 * stats.t.sf(abs(t), df)


def pearson(x, y):
    n = min(len(x), len(y))
    if n < 2:
        return NAN, NAN
    x, y = x[:n], y[:n]
    mx, my = mean_of(x), mean_of(y)
    sxy = sxx = syy = 0.0
    for a, b in zip(x, y):
        sxy += (a - mx) * (b - my)
        sxx += (a - mx) * (a - mx)
        syy += (b - my) * (b - my)
    if not sxx > 0.0 or not syy > 0.0 or not has_spread(x) or not has_spread(y):
        return NAN, NAN
    r = max(-1.0, min(1.0, sxy / math.sqrt(sxx * syy)))
    return r, correlation_p(r, n)


def mid_ranks(x):
    return [float(r) for r in stats.rankdata(x, method="average")]


def spearman(x, y):
    return pearson(mid_ranks(x), mid_ranks(y))


def pitman_morgan(a, b):
    n = min(len(a), len(b))
    if n < 3 or not has_spread(a) or not has_spread(b):
        return NAN, NAN, NAN
    r, _ = pearson([u + v for u, v in zip(a, b)], [u - v for u, v in zip(a, b)])
    if not math.isfinite(r):
        return NAN, NAN, NAN
    if abs(r) >= 1.0:
        return r, math.copysign(math.inf, r), 0.0
    df = n - 2.0
    t = r * math.sqrt(df) / math.sqrt(1.0 - r * r)
    return r, t, 2.0 * stats.t.sf(abs(t), df)


class MT19937_64:
    """std::mt19937_64, so that a drawn permutation null is the one aplnav draws."""

    MASK = (1 << 64) - 1

    def __init__(self, seed):
        self.mt = [seed & self.MASK]
        for i in range(1, 312):
            prev = self.mt[-1]
            self.mt.append((6364136223846793005 * (prev ^ (prev >> 62)) + i) & self.MASK)
        self.index = 312

    def __call__(self):
        if self.index >= 312:
            upper, lower = 0xFFFFFFFF80000000, 0x7FFFFFFF
            mt = self.mt
            for i in range(312):
                x = (mt[i] & upper) | (mt[(i + 1) % 312] & lower)
                xa = x >> 1
                if x & 1:
                    xa ^= 0xB5026F5AA96619E9
                mt[i] = mt[(i + 156) % 312] ^ xa
            self.index = 0
        y = self.mt[self.index]
        self.index += 1
        y ^= (y >> 29) & 0x5555555555555555
        y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000
        y ^= y >> 43
        return y & self.MASK


def uniform_index(rng, n):
    limit = MT19937_64.MASK - MT19937_64.MASK % n
    x = rng()
    while x >= limit:
        x = rng()
    return x % n


def change_correlation(initial, final_values, permutations=10000, seed=1):
    """Pearson(initial, final - initial) and its permutation null: (r, null mean, lower, upper, p_less)."""
    n = min(len(initial), len(final_values))
    x, y = initial[:n], final_values[:n]

    def r_of(yy):
        return pearson(x, differences(x, yy))[0]

    r = r_of(y)
    if not math.isfinite(r):
        return r, NAN, NAN, NAN, NAN
    exact = math.factorial(n) <= permutations
    null = []
    if exact:
        for perm in itertools.permutations(range(n)):
            null.append(r_of([y[i] for i in perm]))
    else:
        rng = MT19937_64(seed)
        for _ in range(permutations):
            yy = list(y)
            for i in range(n - 1, 0, -1):
                j = uniform_index(rng, i + 1)
                yy[i], yy[j] = yy[j], yy[i]
            null.append(r_of(yy))
    finite = sorted(v for v in null if math.isfinite(v))
    if not finite:
        return r, NAN, NAN, NAN, NAN
    b = len(finite)

    def kth(k):
        return finite[int(min(max(k, 1.0), b)) - 1]

    below = sum(1 for v in finite if v <= r + 1e-12)
    p_less = below / b if exact else (below + 1.0) / (b + 1.0)
    return r, mean_of(finite), kth(math.ceil(b * 0.025)), kth(math.ceil(b * 0.975)), p_less


def wilcoxon_p(before, after, exact_max=25):
    """Two-sided p of the paired signed-rank test, zero differences dropped (Wilcoxon's method)."""
    d = [v for v in differences(before, after) if v != 0.0]
    if not d:
        return 1.0
    ranks = mid_ranks([abs(v) for v in d])
    w_plus = total(r for r, v in zip(ranks, d) if v > 0.0)
    if len(d) <= exact_max:
        doubled = [int(round(2.0 * r)) for r in ranks]
        null = [0.0] * (sum(doubled) + 1)
        null[0] = 1.0
        reach = 0
        for r in doubled:
            for s in range(reach, -1, -1):
                here = null[s]
                null[s] = 0.5 * here
                null[s + r] += 0.5 * here
            reach += r
        observed = int(round(2.0 * w_plus))
        less = total(null[s] for s in range(len(null)) if s <= observed)
        greater = total(null[s] for s in range(len(null)) if s >= observed)
        p_less, p_greater = min(1.0, less), min(1.0, greater)
    else:
        mean = 0.5 * total(ranks)
        sd = 0.5 * math.sqrt(total(r * r for r in ranks))
        dev = w_plus - mean
        p_less = stats.norm.cdf((dev + 0.5) / sd)
        p_greater = stats.norm.sf((dev - 0.5) / sd)
    return min(1.0, 2.0 * min(p_less, p_greater))


def cohens_dz(before, after):
    d = differences(before, after)
    sd = math.sqrt(variance_of(d)) if len(d) >= 2 else NAN
    if len(d) < 2 or not sd > 0.0 or not has_spread(d):
        return NAN
    return mean_of(d) / sd


# ---- the table (learning/study.h results_table) ------------------------------------------------

def ratio_change(a, b):
    return 100.0 * (b - a) / a if a != 0.0 and math.isfinite(a) and math.isfinite(b) else NAN


def metric_line(name, initial, final_v, tail):
    a, b = Summary(initial), Summary(final_v)
    if not math.isfinite(a.mean):
        return "  " + pad(name, 20) + "not computed (--no-global)\n"
    t, tp = paired_t_test(initial, final_v, tail)
    f, fp = f_test(initial, final_v)
    r, rp = pearson(initial, differences(initial, final_v))
    line = "  " + pad(name, 20)
    line += pad(fmt("%.3f", a.mean) + " (" + fmt("%.3f", a.sd) + ")", 18)
    line += pad(fmt("%.3f", b.mean) + " (" + fmt("%.3f", b.sd) + ")", 18)
    line += pad(fmt("%+.1f%%", ratio_change(a.mean, b.mean)), 9)
    line += pad("t=" + fmt("%.2f", t) + " p " + p_value(tp), 21)
    line += pad("F=" + fmt("%.2f", f) + " p " + p_value(fp), 19)
    return line + "r=" + fmt("%.2f", r) + " p " + p_value(rp) + "\n"


def variance_line(name, initial, final_v):
    if not math.isfinite(Summary(initial).mean):
        return ""
    r, t, p = pitman_morgan(initial, final_v)
    cr, mean, lower, upper, p_less = change_correlation(initial, final_v)
    return ("  " + pad(name, 20) + pad("r=" + fmt("%.2f", r) + " t=" + fmt("%.2f", t) + " p " + p_value(p), 32) +
            "r=" + fmt("%.2f", cr) + ", null mean " + fmt("%.2f", mean) + " [" + fmt("%.2f", lower) + ", " +
            fmt("%.2f", upper) + "], p(r <= null) " + p_value(p_less) + "\n")


def baseline_line(name, initial, none, final_v, w_star, percent):
    a, nl, f, w = Summary(initial), Summary(none), Summary(final_v), Summary(w_star)
    if not math.isfinite(f.mean):
        return "  " + pad(name, 20) + "not computed\n"
    scale = 100.0 if percent else 1.0
    form = "%.1f%%" if percent else "%.3f"

    def ms(s):
        return fmt(form, scale * s.mean) + " (" + fmt(form, scale * s.sd) + ")" if math.isfinite(s.mean) else "n/a"

    gain = "n/a"
    if math.isfinite(nl.mean):
        gain = (fmt("%+.1f%%" if percent else "%+.3f", scale * (f.mean - nl.mean)) + ", p " +
                p_value(wilcoxon_p(none, final_v)) + ", d_z " + fmt("%+.2f", cohens_dz(none, final_v)))
    return "  " + pad(name, 20) + pad(ms(a), 18) + pad(ms(nl), 20) + pad(ms(f), 18) + pad(ms(w), 20) + gain + "\n"


def results_table(rows, title):
    """The text of results.txt for participants.csv's rows (a DataFrame read by aplnav_export)."""

    def col(name):
        return [float(v) if v is not None and v == v else NAN for v in rows[name].astype(float).tolist()]

    n = len(rows)
    s = title + "\n"
    rules, cons = Summary(col("n_rules")), Summary(col("n_constraints"))
    s += ("specifications: " + str(n) + " participants, rules mean " + fmt("%.1f", rules.mean) + " median " +
          fmt("%.0f", rules.median) + " [" + fmt("%.0f", rules.min) + ", " + fmt("%.0f", rules.max) +
          "], constraints mean " + fmt("%.1f", cons.mean) + " [" + fmt("%.0f", cons.min) + ", " +
          fmt("%.0f", cons.max) + "]\n")
    iters = Summary(col("iterations"))
    converged = int(rows["converged"].sum())
    accepting = int((rows["accepted"] > 0).sum())
    inconsistent_people = int((rows["inconsistent_answers"] > 0).sum())
    inconsistent_answers = int(rows["inconsistent_answers"].sum())
    s += "iterations: mean " + fmt("%.1f", iters.mean) + ", " + str(converged) + " sessions converged before the budget\n\n"

    a_all, a_tasks = col("alpha_all"), col("alpha_tasks")
    sa, st = Summary(a_all), Summary(a_tasks)
    s += "acceptance of alternatives (H1a)       mean    SD\n"
    s += "  alpha_all                             " + fmt("%.3f", sa.mean) + "   " + fmt("%.3f", sa.sd) + "\n"
    s += "  alpha_tasks                           " + fmt("%.3f", st.mean) + "   " + fmt("%.3f", st.sd) + "\n"
    s += "  participants who accepted an alternative: " + str(accepting) + " of " + str(n) + "\n"
    sr, sc = spearman(col("n_rules"), a_tasks), spearman(col("n_constraints"), a_tasks)
    s += ("  Spearman(rules, alpha_tasks) = " + fmt("%.2f", sr[0]) + " (p " + p_value(sr[1]) +
          "), Spearman(constraints, alpha_tasks) = " + fmt("%.2f", sc[0]) + " (p " + p_value(sc[1]) + ")\n\n")

    metrics = [("time ratio, task", "time_ratio_task", "less"), ("time ratio, global", "time_ratio_global", "less"),
               ("entropy ratio", "entropy_ratio", "greater")]
    s += ("metrics (H1b)         initial M (SD)    final M (SD)      change   paired one-sided t   "
          "F-test variances   Pearson(initial, change)\n")
    for name, key, tail in metrics:
        s += metric_line(name, col(key + "_initial"), col(key + "_final"), tail)
    s += "  (t-tests one-sided: time ratios final < initial, entropy ratio final > initial; F-tests two-sided)\n\n"

    s += "paired measures       Pitman-Morgan variances (two-sided) Pearson(initial, change) and its permutation null\n"
    for name, key, _ in metrics:
        s += variance_line(name, col(key + "_initial"), col(key + "_final"))
    s += ("  (the paper's F-test treats the two as independent samples; Pearson(initial, change) is negative by\n"
          "   construction, so it says something only against the null of random re-pairings)\n\n")

    s += ("baselines             initial M (SD)    no-learning M (SD)  final M (SD)      w*-optimal M (SD)   "
          "learning gain (final - no-learning), Wilcoxon p, d_z\n")
    for name, key, _ in metrics:
        s += baseline_line(name, col(key + "_initial"), col(key + "_no_learning"), col(key + "_final"),
                           col(key + "_w_star"), False)
    hidden_initial = col("hidden_cost_excess_initial")
    any_hidden = any(math.isfinite(v) for v in hidden_initial)
    if any_hidden:
        hidden_final = col("hidden_cost_excess_final")
        zeros = [0.0 if math.isfinite(v) else NAN for v in hidden_final]
        s += baseline_line("hidden-cost excess", hidden_initial, col("hidden_cost_excess_no_learning"), hidden_final,
                           zeros, True)
    s += ("  (no-learning: the final rule, argmax 1.w, applied with zero answers; w*-optimal: the participant's own\n"
          "   weights; learning gain tested two-sided, paired, zeros dropped)\n\n")
    if any_hidden:
        s += ("hidden-cost excess over the participants' own best paths (their own cost): initial " +
              fmt("%.1f%%", 100 * Summary(hidden_initial).mean) + ", final " +
              fmt("%.1f%%", 100 * Summary(col("hidden_cost_excess_final")).mean) + "\n")
        outside = rows["w_star_outside_bounds"].fillna(0)
        s += ("hidden weights outside the learner's bounds: " + str(int((outside > 0).sum())) + " of " + str(n) +
              " participants, " + str(int(outside.sum())) + " of " + str(int(rows["n_constraints"].sum())) +
              " weights\n")
    s += ("inconsistent feedback: " + str(inconsistent_people) + " of " + str(n) + " participants, " +
          str(inconsistent_answers) + " answers set aside\n")
    return s


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("export", help="the folder `aplnav study export --out` wrote")
    parser.add_argument("--condition", help="one condition's participants (conditions/NAME/)")
    parser.add_argument("--check", action="store_true", help="compare with the export's results.txt; exit 1 if it differs")
    args = parser.parse_args()

    folder = os.path.join("conditions", args.condition) if args.condition else ""
    try:
        rows = aplnav_export.read_table(args.export, os.path.join(folder, "participants.csv"))
        with open(os.path.join(args.export, folder, "results.txt"), encoding="utf-8") as f:
            reference = f.read()
    except (OSError, ValueError, KeyError) as e:
        sys.stderr.write(f"reproduce_results.py: error: {e}; give the folder `aplnav study export --out` wrote"
                         f"{' and a condition of its conditions.csv' if args.condition else ''}\n")
        return 2
    # the title names the world and the condition's settings, which participants.csv does not hold
    table = results_table(rows, reference.split("\n", 1)[0])
    sys.stdout.write(table)
    if args.check:
        mine, theirs = table.splitlines(), reference.splitlines()
        for k, (a, b) in enumerate(itertools.zip_longest(mine, theirs, fillvalue="<missing>"), start=1):
            if a != b:
                sys.stderr.write(f"results.txt line {k} differs:\n  aplnav: {b}\n  here:   {a}\n")
                return 1
        sys.stderr.write(f"results.txt reproduced: {len(theirs)} lines agree\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
