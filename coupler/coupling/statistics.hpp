#pragma once
// How well a run's series is known (run.stop_when, summary.json): the start-up transient,
// the mean of what follows with its standard error from batch means, the correlation time
// and the effective number of samples, and the criterion that stops a run. Pure functions
// on plain arrays of equally spaced samples.
//
// Transient: MSER-5 (White 1997, Simulation 69:323; White, Cobb & Spratt 2000): the series
// is cut into means of 5 samples y_1..y_m, and the start d* minimising
//   MSER(d) = sum_{i>d} (y_i - mean_{i>d} y)^2 / (m - d)^2,   d <= m / 2,
// is where the transient ends: what it drops buys more precision than the samples cost.
//
// Standard error: the larger of two estimates of the statistical inefficiency g (samples
// per independent sample; 1 for independent samples, (1 + phi) / (1 - phi) for an AR(1)
// series of lag-one correlation phi), each giving SE = sqrt(var(x) g / n):
//  - non-overlapping batch means (e.g. Flyvbjerg & Petersen 1989, J Chem Phys 91:461):
//    b = floor(sqrt(n)) batches of m = n / b samples, g = m var(batch means) / var(x);
//  - the integrated autocorrelation time with Sokal's automatic window (Madras & Sokal
//    1988): g = 2 tau_int, tau_int = 1/2 + sum_{k<=M} rho(k), M the smallest >= 5 tau_int.
// Batch means read low when the correlation is long against a batch (AR(1), phi = 0.98,
// n = 4000: 0.66 of the true SE; a slugging bed, 0.8); the autocorrelation estimate is not
// biased there but scatters more (+-22%). g gives the effective number of samples n / g and
// the integrated correlation time g dt / 2.
#include <cstddef>
#include <span>
#include <string>

namespace cgc::coupling {

/// The mean of a series and how well it is known.
struct MeanEstimate {
  double mean = 0.0;
  double standard_error = 0.0;      ///< of the mean, same unit as the series
  double inefficiency = 1.0;        ///< g: samples per independent sample (>= 1)
  double effective_samples = 0.0;   ///< n / g
  double correlation_time = 0.0;    ///< g dt / 2 [s]
  std::size_t samples = 0;          ///< n, after the transient
};

/// The first sample after the start-up transient of `x` (MSER-5; 0 for fewer than 10 samples).
std::size_t transient_end(std::span<const double> x);

/// The mean of `x` (samples `dt` [s] apart) with its standard error (the larger of batch
/// means and the autocorrelation estimate). Fewer than 4 samples give infinity.
MeanEstimate estimate_mean(std::span<const double> x, double dt);

/// The stop criterion of run.stop_when for one series.
struct StopRule {
  double tolerance = 0.01;  ///< relative: standard error / |mean|, or range / |mean| over the window
  double min_time = 0.0;    ///< never before [s]
  double window = 0.1;      ///< of the steady test [s]
  double horizon = 0.0;     ///< the longest run [s] (run.duration): how far a drift is extrapolated
};

/// What the criterion says of a series after its samples so far.
struct StopCheck {
  bool known = false;        ///< the mean is known to the tolerance
  std::string why;           ///< "steady" (the window changed less than the tolerance) or "precision"
  double transient_end_time = 0.0;  ///< [s] from the series' start
  MeanEstimate estimate;     ///< of the samples after the transient
};

/// Applies `rule` to `x`, samples `dt` [s] apart, the first at t = 0. After the transient
/// and min_time, the series is known when
///  - steady: over its last `window` it varied by less than tolerance |mean|, and its drift
///    there (the least-squares slope) carried on to the horizon would move it by less than
///    that too, so a run to the horizon would end within the tolerance of where this one
///    stops (a bed that still creeps or slugs is not steady); or
///  - precise: with at least 400 samples after the transient (20 batches), its standard
///    error is below tolerance |mean|.
/// Called every coupling step, so its estimate is batch means alone (O(n)) unless the
/// precision test needs the full one; describe_known() reports the full estimate.
StopCheck check_known(std::span<const double> x, double dt, const StopRule& rule);

/// check_known() with the full estimate of the samples after the transient (for the summary).
StopCheck describe_known(std::span<const double> x, double dt, const StopRule& rule);

}  // namespace cgc::coupling
