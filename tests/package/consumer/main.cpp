// An outside project built against the installed adastab package.
#include <adastab/core/checks.hpp>
#include <iostream>

int main() {
  Eigen::Matrix2d q = Eigen::Matrix2d::Identity();
  adastab::require_positive_definite("q", q);
  try {
    adastab::require_positive_definite("q", Eigen::Matrix2d::Zero().eval());
    return 1;
  } catch (const adastab::InvalidArgument&) {
  }
  std::cout << "consumer: ok\n";
  return 0;
}
