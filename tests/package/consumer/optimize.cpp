// An outside program that links adastab::optimize: the optimal constant
// damping of a semi-active damper on an undamped oscillator (Eq. 3.96, NLopt
// BOBYQA), checked against the cost at the ends of the admissible interval.
#include <adastab/baseline/optimal_passive.hpp>

#include <iostream>
#include <vector>

int main() {
  using Mat = Eigen::MatrixXd;
  using Vec = Eigen::VectorXd;
  Mat A(2, 2);
  A << 0, 1, -1, 0;
  Mat B1 = Mat::Zero(2, 2);
  B1(1, 1) = -1.0;  // damper force -u v
  const std::vector<Mat> B{B1};
  Mat Bz(2, 1);
  Bz << 0, 1;
  Vec lo(1), hi(1);
  lo << 0.05;
  hi << 5.0;
  const Mat Q = Mat::Identity(2, 2);
  const auto r = adastab::baseline::optimal_passive<double>(A, B, Bz, lo, hi, Q);
  const adastab::baseline::PassiveCost<double> cost(A, B, Bz, lo, hi, Q);
  if (!(r.u0(0) > lo(0) && r.u0(0) < hi(0))) return 1;
  if (!(r.cost <= cost(lo) && r.cost <= cost(hi))) return 1;
  std::cout << "consumer_optimize: ok (u0* = " << r.u0(0) << ", cost " << r.cost << ", " << r.evaluations
            << " evaluations)\n";
  return 0;
}
