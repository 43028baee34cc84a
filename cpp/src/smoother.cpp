#include "kinfilter/smoother.hpp"

#include <algorithm>
#include <cmath>

namespace kinfilter {

void local_quadratic_weights(const std::vector<double>& t_s, double t_eval_s, std::vector<double>& w) {
  const int n = static_cast<int>(t_s.size());
  double reach = 0.0;
  for (const double t : t_s) reach = std::max(reach, std::abs(t - t_eval_s));
  // The kernel reaches just past the farthest sample, so that sample keeps a small weight.
  const double bandwidth = reach * (1.0 + 1e-3) + 1e-12;
  const int degree = std::min(2, n - 1);
  // B^T K B, B's row i being (1, u_i, u_i^2), holds the kernel's moments m_k = sum_i w_i u_i^k,
  // m_0 to m_4. Times in units of the bandwidth keep it well conditioned.
  w.resize(n);
  double m[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < n; ++i) {
    const double u = (t_s[i] - t_eval_s) / bandwidth;
    const double a = std::abs(u);
    const double c = 1.0 - a * a * a;
    w[i] = c * c * c;  // the tricube kernel, for now
    double power = w[i];
    for (int k = 0; k <= 2 * degree; ++k, power *= u) m[k] += power;
  }
  // Weighted least squares: the fit's value at t_eval is its constant coefficient,
  // e0^T (B^T K B)^-1 B^T K x, linear in the samples x. The first row of the inverse, r, is the
  // first row of the adjugate over the determinant.
  double r[3] = {0.0, 0.0, 0.0};
  if (degree == 0) {
    r[0] = 1.0 / m[0];
  } else if (degree == 1) {
    const double det = m[0] * m[2] - m[1] * m[1];
    r[0] = m[2] / det;
    r[1] = -m[1] / det;
  } else {
    const double c0 = m[2] * m[4] - m[3] * m[3];
    const double c1 = m[2] * m[3] - m[1] * m[4];
    const double c2 = m[1] * m[3] - m[2] * m[2];
    const double det = m[0] * c0 + m[1] * c1 + m[2] * c2;
    r[0] = c0 / det;
    r[1] = c1 / det;
    r[2] = c2 / det;
  }
  for (int i = 0; i < n; ++i) {
    const double u = (t_s[i] - t_eval_s) / bandwidth;
    w[i] *= r[0] + u * (r[1] + u * r[2]);
  }
}

}  // namespace kinfilter
