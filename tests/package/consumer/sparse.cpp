// An outside program that links adastab::sparse: factor a sparse SPD matrix
// (the 1-D Laplacian) with the CHOLMOD wrapper and check the residual of a
// solve. The program itself includes no SuiteSparse header.
#include <adastab/structures/sparse_cholesky.hpp>

#include <iostream>
#include <vector>

int main() {
  using adastab::structures::SparseCholesky;
  const int n = 200;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0);
    if (i + 1 < n) {
      t.emplace_back(i + 1, i, -1.0);
      t.emplace_back(i, i + 1, -1.0);
    }
  }
  SparseCholesky::SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  SparseCholesky chol;
  chol.factor(A, "A");
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  Eigen::VectorXd x(n);
  chol.solve_into(b, x);
  const double rel = (A * x - b).norm() / b.norm();
  if (!(rel < 1e-10)) return 1;
  std::cout << "consumer_sparse: ok (residual " << rel << ")\n";
  return 0;
}
