// The run-length statistics (coupling/statistics.hpp) on synthetic series whose answers
// are known: AR(1) processes (mean, standard error of the mean and correlation time in
// closed form) and a step followed by a constant.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "coupling/statistics.hpp"

namespace cgc::coupling {
namespace {

/// x_k = mu + phi (x_{k-1} - mu) + e_k, e ~ N(0, 1), started in its stationary distribution.
std::vector<double> ar1(std::size_t n, double mu, double phi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> x(n);
  double v = e(rng) / std::sqrt(1.0 - phi * phi);
  for (std::size_t k = 0; k < n; ++k) {
    v = phi * v + e(rng);
    x[k] = mu + v;
  }
  return x;
}

TEST(Statistics, BatchMeansGiveTheStandardErrorAndCorrelationTimeOfAnAr1Series) {
  // phi = 0.9: var = 1 / (1 - phi^2), g = (1 + phi) / (1 - phi) = 19, SE = sqrt(var g / n).
  const double phi = 0.9, dt = 1e-3;
  const std::size_t n = 40000;
  const double var = 1.0 / (1.0 - phi * phi), g = (1.0 + phi) / (1.0 - phi);
  const double se = std::sqrt(var * g / static_cast<double>(n));
  // Over independent series the estimate scatters by 1 / sqrt(2 (b - 1)) = 5% (b = 200
  // batches) and is biased low by about the correlation length over the batch, 10 / 200:
  // 20% covers both at more than three standard deviations. g and the correlation time go
  // as SE^2, so they scatter twice as much: 35%.
  for (unsigned seed : {1u, 2u, 3u}) {
    const MeanEstimate m = estimate_mean(ar1(n, 5.0, phi, seed), dt);
    EXPECT_NEAR(m.standard_error / se, 1.0, 0.2) << seed;
    EXPECT_NEAR(m.inefficiency / g, 1.0, 0.35) << seed;
    EXPECT_NEAR(m.correlation_time / (0.5 * g * dt), 1.0, 0.35) << seed;
    EXPECT_NEAR(m.effective_samples * g / n, 1.0, 0.35) << seed;
    EXPECT_LT(std::fabs(m.mean - 5.0), 4.0 * se) << seed;
  }
  // Independent samples: g = 1.
  const MeanEstimate w = estimate_mean(ar1(n, 0.0, 0.0, 7), dt);
  EXPECT_NEAR(w.inefficiency, 1.0, 0.35);
  EXPECT_NEAR(w.standard_error, 1.0 / std::sqrt(static_cast<double>(n)), 0.2 / std::sqrt(static_cast<double>(n)));
}

TEST(Statistics, ALongCorrelationAgainstTheBatchesIsNotReadLow) {
  // phi = 0.98 (g = 99, a correlation of about 50 samples) over n = 4000: batches of 63
  // samples are about one correlation length, and batch means alone read 0.66 of the true
  // SE on average (40 series in a Python check of the same estimator). The autocorrelation
  // estimate is unbiased there and scatters by 22%: every one of the 8 series here within
  // [0.55, 1.7] (three of its standard deviations, skewed as a variance is), their mean
  // within 0.85 to 1.25 of theory (8 series: 8% scatter of the mean, plus the bias of the
  // window).
  const double phi = 0.98;
  const std::size_t n = 4000;
  const double se = std::sqrt((1.0 + phi) / (1.0 - phi) / (1.0 - phi * phi) / static_cast<double>(n));
  double sum = 0.0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const double r = estimate_mean(ar1(n, 0.0, phi, seed), 1e-3).standard_error / se;
    EXPECT_GT(r, 0.55) << seed;
    EXPECT_LT(r, 1.7) << seed;
    sum += r;
  }
  EXPECT_GT(sum / 8.0, 0.85);
  EXPECT_LT(sum / 8.0, 1.25);
}

TEST(Statistics, TheTransientOfAStepEndsWhereTheStepDoes) {
  std::vector<double> x(1000);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = k < 100 ? 10.0 : 1.0 + (k % 2 ? 0.01 : -0.01);
  const std::size_t end = transient_end(x);
  EXPECT_GE(end, 100u);
  EXPECT_LE(end, 105u);  // MSER-5 cuts in batches of 5
  // A stationary series has no transient to speak of.
  EXPECT_LE(transient_end(ar1(2000, 3.0, 0.5, 11)), 100u);
}

TEST(Statistics, AFluctuatingSeriesIsKnownWhenTheoryPredicts) {
  // mu = 10, phi = 0.8: var = 1 / 0.36, g = 9. A 1% standard error of the mean (0.1) needs
  // n = var g / 0.1^2 = 2500 samples; the batch-means estimate scatters by about 10% at
  // b = 50 batches, so the stop is within [0.6, 1.6] x 2500 (the square of 1 -+ 3 x 10%
  // and more).
  const std::vector<double> x = ar1(8000, 10.0, 0.8, 5);
  const StopRule rule{0.01, 0.0, 0.02, 10.0};
  std::size_t stop = 0;
  for (std::size_t n = 20; n <= x.size() && stop == 0; n += 10)
    if (check_known(std::span(x).first(n), 1e-3, rule).known) stop = n;
  ASSERT_GT(stop, 0u);
  EXPECT_GT(stop, 1500u);
  EXPECT_LT(stop, 4000u);
  const StopCheck c = check_known(std::span(x).first(stop), 1e-3, rule);
  EXPECT_EQ(c.why, "precision");
  EXPECT_LT(c.estimate.standard_error, 0.1);
}

TEST(Statistics, ASteadySeriesIsKnownOnceItsWindowIsFlat) {
  // A gas spinning up: 1000 (1 - exp(-t / 5 ms)), sampled every 1 ms. With a 20 ms window and
  // a 1e-3 tolerance it is steady once 1000 exp(-t/tau) (1 - exp(-W/tau)) < 1: t > 34 ms + W.
  std::vector<double> x(200);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = 1000.0 * (1.0 - std::exp(-static_cast<double>(k + 1) / 5.0));
  const StopRule rule{1e-3, 0.0, 0.02};
  std::size_t stop = 0;
  for (std::size_t n = 20; n <= x.size() && stop == 0; ++n)
    if (check_known(std::span(x).first(n), 1e-3, rule).known) stop = n;
  EXPECT_GE(stop, 50u);
  EXPECT_LE(stop, 60u);
  EXPECT_EQ(check_known(std::span(x).first(stop), 1e-3, rule).why, "steady");
  // Not before min_time.
  EXPECT_FALSE(check_known(std::span(x).first(stop), 1e-3, StopRule{1e-3, 0.1, 0.02}).known);
}

}  // namespace
}  // namespace cgc::coupling
