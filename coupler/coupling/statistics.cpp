#include "coupling/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "coupling/measure.hpp"

namespace cgc::coupling {
namespace {

constexpr std::size_t kMserBatch = 5;
constexpr std::size_t kMinBatches = 20;
constexpr double kSokalWindow = 5.0;

/// Population variance of x about its mean `m`.
double variance(std::span<const double> x, double m) {
  double s2 = 0.0;
  for (double v : x) s2 += (v - m) * (v - m);
  return s2 / static_cast<double>(x.size());
}

/// Sokal's integrated autocorrelation time of x about its mean `m` with variance `var` [in
/// samples]: tau(M) = 1/2 + sum_{k=1..M} rho(k), with the smallest window M >= kSokalWindow
/// tau(M) (Madras & Sokal 1988, J Stat Phys 50:109; Sokal 1997). A series too short for such
/// a window (it keeps correlating to M = n / 4, as a drifting one does) gets the tau of that
/// longest window, or n / 4 if larger: its mean is not known.
double integrated_autocorrelation(std::span<const double> x, double m, double var) {
  const std::size_t n = x.size(), last = n / 4;
  if (var <= 0.0 || last < 1) return 0.5;
  double tau = 0.5;
  for (std::size_t lag = 1; lag <= last; ++lag) {
    double c = 0.0;
    for (std::size_t k = 0; k + lag < n; ++k) c += (x[k] - m) * (x[k + lag] - m);
    tau += c / (static_cast<double>(n) * var);
    if (static_cast<double>(lag) >= kSokalWindow * tau) return tau;
  }
  return std::max(tau, static_cast<double>(last));
}

}  // namespace

std::size_t transient_end(std::span<const double> x) {
  const std::size_t m = x.size() / kMserBatch;
  if (m < 2) return 0;
  std::vector<double> y(m);
  for (std::size_t i = 0; i < m; ++i) {
    double s = 0.0;
    for (std::size_t k = 0; k < kMserBatch; ++k) s += x[i * kMserBatch + k];
    y[i] = s / kMserBatch;
  }
  // Suffix sums of y and y^2 give each MSER(d) in O(1).
  std::vector<double> s1(m + 1, 0.0), s2(m + 1, 0.0);
  for (std::size_t i = m; i-- > 0;) {
    s1[i] = s1[i + 1] + y[i];
    s2[i] = s2[i + 1] + y[i] * y[i];
  }
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= m / 2; ++d) {
    const double k = static_cast<double>(m - d);
    const double ss = std::max(0.0, s2[d] - s1[d] * s1[d] / k);  // sum of squared deviations
    const double value = ss / (k * k);
    if (value < best_value * (1.0 - 1e-12)) {  // ties keep the earliest start
      best_value = value;
      best = d;
    }
  }
  return best * kMserBatch;
}

namespace {

/// The mean of `x` with the batch-means standard error alone (the cheap half of
/// estimate_mean: O(n)); `acf`: also the autocorrelation estimate (O(n M)), the larger kept.
MeanEstimate estimate(std::span<const double> x, double dt, bool acf) {
  MeanEstimate e;
  e.samples = x.size();
  if (x.empty()) return e;
  e.mean = coupling::mean(x);
  const double var = variance(x, e.mean);
  if (x.size() < 4) {
    e.standard_error = std::numeric_limits<double>::infinity();
    return e;
  }
  const std::size_t b = static_cast<std::size_t>(std::sqrt(static_cast<double>(x.size())));
  const std::size_t m = x.size() / b;
  std::vector<double> means(b);
  for (std::size_t j = 0; j < b; ++j) {
    double s = 0.0;
    for (std::size_t k = 0; k < m; ++k) s += x[j * m + k];
    means[j] = s / static_cast<double>(m);
  }
  const double bvar = variance(means, coupling::mean(means));
  const double bvar_sample = bvar * static_cast<double>(b) / static_cast<double>(b - 1);
  const double batch_se = std::sqrt(bvar_sample / static_cast<double>(b));
  // Batches of sqrt(n) samples shorter than the correlation (a slugging bed's period) make
  // batch means read low; the autocorrelation estimate does not, but scatters more. The
  // larger of the two is the one trusted.
  const double g_acf = acf ? 2.0 * integrated_autocorrelation(x, e.mean, var) : 1.0;
  const double acf_se = std::sqrt(var * g_acf / static_cast<double>(x.size()));
  e.standard_error = std::max(batch_se, acf_se);
  e.inefficiency = var > 0.0 ? std::max({1.0, static_cast<double>(m) * bvar_sample / var, g_acf}) : 1.0;
  e.effective_samples = static_cast<double>(x.size()) / e.inefficiency;
  e.correlation_time = 0.5 * e.inefficiency * dt;
  return e;
}

}  // namespace

MeanEstimate estimate_mean(std::span<const double> x, double dt) { return estimate(x, dt, true); }

StopCheck check_known(std::span<const double> x, double dt, const StopRule& rule) {
  StopCheck c;
  if (x.empty()) return c;
  const std::size_t start = transient_end(x);
  c.transient_end_time = static_cast<double>(start) * dt;
  const std::span<const double> kept = x.subspan(start);
  // Batch means first: the full estimate's error is never smaller, so it is needed only
  // where batch means alone would call the series known (or below, to report it).
  c.estimate = estimate(kept, dt, false);
  const double t = static_cast<double>(x.size() - 1) * dt;  // of the last sample
  if (t < rule.min_time || kept.size() < 20) return c;
  const double scale = rule.tolerance * std::fabs(c.estimate.mean);
  const std::size_t w = std::max<std::size_t>(2, static_cast<std::size_t>(std::llround(rule.window / dt)));
  if (kept.size() >= w) {
    const auto tail = kept.last(w);
    const auto [lo, hi] = std::minmax_element(tail.begin(), tail.end());
    // Least-squares slope over the window, per sample.
    const double mid = 0.5 * static_cast<double>(w - 1);
    double sxy = 0.0, sxx = 0.0, ybar = 0.0;
    for (double v : tail) ybar += v;
    ybar /= static_cast<double>(w);
    for (std::size_t k = 0; k < w; ++k) {
      const double u = static_cast<double>(k) - mid;
      sxy += u * (tail[k] - ybar);
      sxx += u * u;
    }
    const double drift = std::fabs(sxy / sxx) / dt * std::max(rule.horizon - t, 0.0);  // to the horizon
    if (*hi - *lo < scale && drift < scale) {
      c.known = true;
      c.why = "steady";
      return c;
    }
  }
  // Batch means need batches enough for their spread to mean something: at least
  // kMinBatches (n >= kMinBatches^2 samples), so a lucky early stretch does not stop a run.
  if (kept.size() >= kMinBatches * kMinBatches && c.estimate.standard_error < scale) {
    c.estimate = estimate_mean(kept, dt);
    if (c.estimate.standard_error < scale) {
      c.known = true;
      c.why = "precision";
    }
  }
  return c;
}

StopCheck describe_known(std::span<const double> x, double dt, const StopRule& rule) {
  StopCheck c = check_known(x, dt, rule);
  c.estimate = estimate_mean(x.subspan(transient_end(x)), dt);
  return c;
}

}  // namespace cgc::coupling
