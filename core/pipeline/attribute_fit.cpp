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

// The mass matrix of the faces with area, assembled as Eigen's setFromTriplets would from the
// triplets (unknown[c[i]], unknown[c[j]], A/12 (i == j ? 2 : 1)) of each face in order, i and j
// in 0..2: the same matrix to the bit (each entry sums its faces' terms in face order, rows
// sorted in each column), without the triplets and the transposed copy it goes through.
Eigen::SparseMatrix<double> mass_matrix(const VertexAttributes& attributes,
                                        const std::vector<double>& areas,
                                        const std::vector<int>& unknown, int unknowns) {
  const size_t faces = attributes.corners.size();
  // The faces at each unknown, in face order (a face twice if it holds it twice).
  std::vector<int> first(static_cast<size_t>(unknowns) + 1, 0);
  for (size_t f = 0; f < faces; ++f) {
    if (!(areas[f] > 0)) continue;
    for (uint32_t a : attributes.corners[f]) ++first[unknown[a] + 1];
  }
  for (int u = 0; u < unknowns; ++u) first[u + 1] += first[u];
  std::vector<uint32_t> at(static_cast<size_t>(first[unknowns]));
  std::vector<int> next(first.begin(), first.end() - 1);
  for (size_t f = 0; f < faces; ++f) {
    if (!(areas[f] > 0)) continue;
    for (uint32_t a : attributes.corners[f]) at[next[unknown[a]]++] = static_cast<uint32_t>(f);
  }

  Eigen::SparseMatrix<double> mass(unknowns, unknowns);
  std::vector<int> rows;       // of the column being assembled, in first-seen order
  std::vector<double> values;  // of those rows
  std::vector<int> slot(static_cast<size_t>(unknowns), -1);  // row -> index into rows
  std::vector<int> inner;
  std::vector<double> entries;
  inner.reserve(static_cast<size_t>(first[unknowns]));
  entries.reserve(static_cast<size_t>(first[unknowns]));
  std::vector<int> outer(static_cast<size_t>(unknowns) + 1, 0);
  std::vector<int> order;
  for (int col = 0; col < unknowns; ++col) {
    rows.clear();
    values.clear();
    for (int k = first[col]; k < first[col + 1]; ++k) {
      const uint32_t f = at[static_cast<size_t>(k)];
      if (k > first[col] && at[static_cast<size_t>(k) - 1] == f) continue;  // the same face again
      const Triangle& c = attributes.corners[f];
      // Face f's triplets of this column, in their order: (i, j) row-major with unknown[c[j]]
      // the column.
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          if (unknown[c[j]] != col) continue;
          const int row = unknown[c[i]];
          const double v = areas[f] / 12 * (i == j ? 2 : 1);
          if (slot[row] < 0) {
            slot[row] = static_cast<int>(rows.size());
            rows.push_back(row);
            values.push_back(v);
          } else {
            values[static_cast<size_t>(slot[row])] += v;
          }
        }
      }
    }
    order.resize(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) order[r] = static_cast<int>(r);
    std::sort(order.begin(), order.end(), [&](int x, int y) { return rows[x] < rows[y]; });
    for (int r : order) {
      inner.push_back(rows[r]);
      entries.push_back(values[r]);
      slot[rows[r]] = -1;
    }
    outer[col + 1] = static_cast<int>(inner.size());
  }
  mass.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), mass.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), mass.innerIndexPtr());
  std::copy(entries.begin(), entries.end(), mass.valuePtr());
  return mass;
}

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
  const Eigen::SparseMatrix<double> mass = mass_matrix(attributes, areas, unknown, unknowns);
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
