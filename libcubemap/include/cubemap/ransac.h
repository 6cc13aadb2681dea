#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

namespace cubemap {

/// Options of the generic RANSAC loop.
struct RansacOptions {
  uint64_t seed = 0;  ///< the same seed gives the same result
  int max_iterations = 10000;
  int min_iterations = 0;      ///< a floor under the adaptive stop (0: the stop alone decides)
  double confidence = 0.9999;  ///< stop once an all-inlier sample was drawn this surely

  void validate() const {
    if (max_iterations < 1 || min_iterations < 0 || min_iterations > max_iterations) {
      throw std::invalid_argument(
          "RansacOptions: need 0 <= min_iterations <= max_iterations, max >= 1");
    }
    if (!(confidence > 0.0 && confidence < 1.0)) {
      throw std::invalid_argument("RansacOptions: confidence must lie in (0, 1)");
    }
  }
};

/// What a RANSAC run did.
struct RansacStats {
  int iterations = 0;
  size_t num_inliers = 0;
  double inlier_ratio = 0.0;
  double score = std::numeric_limits<double>::infinity();  ///< MSAC cost of the best model
  double time_ms = 0.0;
};

/// Iterations needed to draw an all-inlier sample of `sample_size` with `confidence`.
inline int ransac_iterations_needed(double inlier_ratio, size_t sample_size, double confidence) {
  const double all_inliers = std::pow(inlier_ratio, static_cast<double>(sample_size));
  if (all_inliers >= 1.0) return 0;
  if (all_inliers <= 0.0) return std::numeric_limits<int>::max();
  // log1p: an all-inlier probability below 1e-16 would round 1 - p to 1, a zero denominator.
  const double n = std::log1p(-confidence) / std::log1p(-all_inliers);
  if (!(n <= 1e9)) return std::numeric_limits<int>::max();  // also a confidence of 1 (inf)
  return n <= 0.0 ? 0 : static_cast<int>(std::ceil(n));
}

/// Whether an estimator offers local optimization (LO-RANSAC, Chum et al. 2003):
///   bool local_optimize(const Model& best, Model* improved) const;  // a better fit on its inliers
template <typename Estimator, typename = void>
struct has_local_optimization : std::false_type {};
template <typename Estimator>
struct has_local_optimization<Estimator,
                              std::void_t<decltype(std::declval<const Estimator&>().local_optimize(
                                  std::declval<const typename Estimator::Model&>(),
                                  std::declval<typename Estimator::Model*>()))>> : std::true_type {
};

/// MSAC's score of squared errors against per-datum bounds: e2 / bound for an inlier
/// (e2 < bound), 1 otherwise, summed over i < n; returns early once above `bail_out`.
template <typename SquaredError>
double msac_score(size_t n, const std::vector<double>& bounds, const SquaredError& squared_error,
                  double bail_out, size_t* num_inliers) {
  double score = 0.0;
  *num_inliers = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e2 = squared_error(i);
    if (e2 < bounds[i]) {
      score += e2 / bounds[i];
      ++*num_inliers;
    } else {
      score += 1.0;
    }
    if (score > bail_out) return score;
  }
  return score;
}

/// Per datum: 1 where its squared error is below its bound; `count` (optional) gets the sum.
template <typename SquaredError>
std::vector<char> inlier_flags(size_t n, const std::vector<double>& bounds,
                               const SquaredError& squared_error, size_t* count) {
  std::vector<char> flags(n, 0);
  size_t inliers = 0;
  for (size_t i = 0; i < n; ++i) inliers += flags[i] = squared_error(i) < bounds[i];
  if (count) *count = inliers;
  return flags;
}

/// RANSAC with MSAC scoring over an estimator (PoseLib's shape):
///   using Model;  size_t sample_size() const;  size_t num_data() const;
///   void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const;
///   double score_model(const Model&, double bail_out, size_t* num_inliers) const;
///       // lower is better; may stop early and return a value above `bail_out` once the
///       // score is sure to exceed it
///   void refine_model(Model*) const;                                 // on its inliers
/// and optionally local_optimize (above): run on each new best model, it lifts the inlier count
/// a minimal sample's noise leaves low, so that the adaptive stop comes sooner.
/// Returns the stats; `best` is left untouched when no model was generated.
template <typename Estimator>
RansacStats ransac(const Estimator& estimator, const RansacOptions& options,
                   typename Estimator::Model* best) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  RansacStats stats;
  const size_t n = estimator.num_data();
  const size_t k = estimator.sample_size();
  auto finish = [&]() {
    stats.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
  };
  if (n < k) return finish();

  std::mt19937_64 rng(options.seed);
  std::vector<size_t> indices(n);
  for (size_t i = 0; i < n; ++i) indices[i] = i;
  std::vector<size_t> sample(k);
  std::vector<typename Estimator::Model> models;
  int needed = options.max_iterations;
  bool have_model = false;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (iteration >= options.min_iterations && iteration >= needed) break;
    // Partial Fisher-Yates: the first k entries become a uniform sample without repeats.
    for (size_t i = 0; i < k; ++i) {
      std::uniform_int_distribution<size_t> pick(i, n - 1);
      std::swap(indices[i], indices[pick(rng)]);
      sample[i] = indices[i];
    }
    ++stats.iterations;
    models.clear();
    estimator.generate_models(sample, &models);
    for (const auto& model : models) {
      size_t inliers = 0;
      const double score = estimator.score_model(model, stats.score, &inliers);
      if (score < stats.score) {
        stats.score = score;
        stats.num_inliers = inliers;
        *best = model;
        have_model = true;
        if constexpr (has_local_optimization<Estimator>::value) {
          typename Estimator::Model improved;
          if (estimator.local_optimize(*best, &improved)) {
            size_t improved_inliers = 0;
            const double improved_score =
                estimator.score_model(improved, stats.score, &improved_inliers);
            if (improved_score < stats.score) {
              stats.score = improved_score;
              stats.num_inliers = improved_inliers;
              *best = improved;
            }
          }
        }
        needed = ransac_iterations_needed(static_cast<double>(stats.num_inliers) / n, k,
                                          options.confidence);
      }
    }
  }
  if (have_model) {
    typename Estimator::Model refined = *best;
    estimator.refine_model(&refined);
    size_t inliers = 0;
    const double score =
        estimator.score_model(refined, std::numeric_limits<double>::infinity(), &inliers);
    if (score <= stats.score) {
      *best = refined;
      stats.score = score;
      stats.num_inliers = inliers;
    }
  }
  stats.inlier_ratio = n > 0 ? static_cast<double>(stats.num_inliers) / n : 0.0;
  return finish();
}

}  // namespace cubemap
