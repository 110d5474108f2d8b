// apo_kb's driver for the peer's PCCCalculator (j-taka/PolyhedralConvexCones):
// reads contact sets from stdin (a count, then per set its rows and columns and
// the rows a_i, each an allowed twist x satisfying a_i . x >= 0) and writes, per
// set, the peer's dual: its maintaining directions (free both ways) and its
// detaching directions (free one way), each as rows and columns, then the rows.
#include "PCCCalculator.h"
#include <iomanip>
#include <iostream>

int main() {
  int sets = 0;
  std::cin >> sets;
  std::cout << std::setprecision(12);
  for (int s = 0; s < sets; ++s) {
    int rows = 0, cols = 0;
    std::cin >> rows >> cols;
    Eigen::MatrixXd a(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) std::cin >> a(i, j);
    PCCCalculator pcc;
    Eigen::MatrixXd maintaining, detaching;
    pcc.Dual(maintaining, detaching, a);
    std::cout << maintaining.rows() << " " << maintaining.cols() << "\n" << maintaining << "\n"
              << detaching.rows() << " " << detaching.cols() << "\n" << detaching << "\n";
  }
  return 0;
}
