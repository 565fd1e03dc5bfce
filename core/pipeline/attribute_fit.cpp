#include "pipeline/attribute_fit.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <limits>

namespace nonobtuse {

namespace {

double area(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
  return 0.5 * ((b - a) % (c - a)).norm();
}

// The P1 mass matrix is well conditioned on faces with angles in the bound; a few dozen
// iterations reach float32's resolution, which is all the writer keeps.
constexpr double kTolerance = 1e-9;
constexpr int kMaxIterations = 200;

}  // namespace

void fit_attributes(const TriangleMesh& output, const std::vector<EdgeMidpointSamples>& samples,
                    const VertexAttributes& range_of, VertexAttributes& attributes) {
  if (samples.empty()) return;
  const size_t faces = attributes.corners.size();
  std::vector<double> areas(faces);
  for (size_t f = 0; f < faces; ++f) areas[f] = area(output, output.triangles[f]);
  // A vertex whose faces all have no area has nothing to fit against: it keeps its value.
  std::vector<int> unknown(attributes.size(), -1);
  int unknowns = 0;
  for (size_t f = 0; f < faces; ++f) {
    if (!(areas[f] > 0)) continue;
    for (uint32_t a : attributes.corners[f])
      if (unknown[a] < 0) unknown[a] = unknowns++;
  }
  if (unknowns == 0) return;

  // Per face: M_f = A/12 [2 1 1; 1 2 1; 1 1 2]; b_i = A/6 (f(m_ij) + f(m_ki)).
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(faces * 9);
  for (size_t f = 0; f < faces; ++f) {
    if (!(areas[f] > 0)) continue;
    const Triangle& c = attributes.corners[f];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        entries.emplace_back(unknown[c[i]], unknown[c[j]], areas[f] / 12 * (i == j ? 2 : 1));
    }
  }
  Eigen::SparseMatrix<double> mass(unknowns, unknowns);
  mass.setFromTriplets(entries.begin(), entries.end());
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(kTolerance);
  cg.setMaxIterations(kMaxIterations);
  cg.compute(mass);

  for (const EdgeMidpointSamples& s : samples) {
    AttributeChannel& channel = attributes.channels[s.channel];
    const Eigen::Index n = channel.components;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, n), guess(unknowns, n);
    for (size_t f = 0; f < faces; ++f) {
      if (!(areas[f] > 0)) continue;
      const Triangle& c = attributes.corners[f];
      // Edges i (corners i, i+1) and i+2 (corners i+2, i) meet at corner i.
      for (int i = 0; i < 3; ++i) {
        const double* m0 = &s.values[(3 * f + i) * n];
        const double* m1 = &s.values[(3 * f + (i + 2) % 3) * n];
        for (Eigen::Index k = 0; k < n; ++k)
          rhs(unknown[c[i]], k) += areas[f] / 6 * (m0[k] + m1[k]);
      }
    }
    for (size_t a = 0; a < unknown.size(); ++a) {
      if (unknown[a] < 0) continue;
      for (Eigen::Index k = 0; k < n; ++k) guess(unknown[a], k) = channel.values[a * n + k];
    }
    const Eigen::MatrixXd fitted = cg.solveWithGuess(rhs, guess);
    // The input's range per component (a colour stays in [0, 1], a UV inside its atlas).
    std::vector<double> lo(n, std::numeric_limits<double>::infinity()), hi(n, -lo[0]);
    if (const AttributeChannel* in = range_of.find(channel.name)) {
      for (size_t v = 0; v < in->values.size(); ++v) {
        lo[v % n] = std::min(lo[v % n], in->values[v]);
        hi[v % n] = std::max(hi[v % n], in->values[v]);
      }
    }
    for (size_t a = 0; a < unknown.size(); ++a) {
      if (unknown[a] < 0) continue;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double v = fitted(unknown[a], k);
        if (!std::isfinite(v)) continue;
        channel.values[a * n + k] = lo[k] <= hi[k] ? std::clamp(v, lo[k], hi[k]) : v;
      }
    }
  }
}

}  // namespace nonobtuse
