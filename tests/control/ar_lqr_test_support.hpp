// Shared by the AR-LQR controller tests: random discretised plants, AR
// disturbance signals with prescribed poles, identifier options.
#pragma once

#include <algorithm>
#include <complex>
#include <random>
#include <vector>

#include "adastab/control/augmented_model.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"
#include "support/random_systems.hpp"

namespace adastab::test {
using Mat = Eigen::MatrixXd;
using adastab::control::DiscretePlant;

// A random damped mechanical plant, discretised with h.
inline DiscretePlant<double> random_plant(Eigen::Index dof, Eigen::Index m, Eigen::Index nd, double h,
                                   std::mt19937& rng) {
  auto sys = adastab::test::mechanical_system<double>(dof, m, rng);
  Mat Bz = Mat::Zero(2 * dof, nd);
  Bz.bottomRows(dof) = adastab::test::random_gaussian<double>(dof, nd, rng);
  return DiscretePlant<double>::from_continuous(sys.A, sys.B, Bz, h);
}

// A disturbance signal with AR poles `poles` (complex pairs given once, with
// their conjugates implied) plus white noise of size `noise`.
struct ArSignal {
  std::vector<double> a;  // z(k) = sum a_j z(k - j) + noise
  std::vector<double> past;
  double noise;
  std::normal_distribution<double> g{0.0, 1.0};
  ArSignal(const std::vector<std::complex<double>>& poles, double noise_) : noise(noise_) {
    // polynomial prod (1 - p q^-1) with conjugates for complex p
    std::vector<std::complex<double>> c{1.0};
    auto mul = [&](std::complex<double> p) {
      std::vector<std::complex<double>> d(c.size() + 1, 0.0);
      for (std::size_t i = 0; i < c.size(); ++i) {
        d[i] += c[i];
        d[i + 1] -= p * c[i];
      }
      c = d;
    };
    for (auto p : poles) {
      mul(p);
      if (p.imag() != 0.0) mul(std::conj(p));
    }
    for (std::size_t i = 1; i < c.size(); ++i) a.push_back(-c[i].real());
    past.assign(a.size(), 0.0);
    past[0] = 1.0;
  }
  double next(std::mt19937& rng) {
    double z = noise * g(rng);
    for (std::size_t j = 0; j < a.size(); ++j) z += a[j] * past[j];
    for (std::size_t j = past.size() - 1; j > 0; --j) past[j] = past[j - 1];
    past[0] = z;
    return z;
  }
};

inline adastab::identify::SlidingArOptions<double> id_opts(Eigen::Index n_max, Eigen::Index smin, Eigen::Index S) {
  adastab::identify::SlidingArOptions<double> o;
  o.n_max = n_max;
  o.min_samples = smin;
  o.capacity = S;
  return o;
}

inline double rel(const Mat& a, const Mat& b) {
  const double s = std::max(b.norm(), 1e-300);
  return (a - b).norm() / s;
}

}  // namespace adastab::test
