#include "mesh/spatial_order.h"

#include "mesh/morton.h"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// The order of indices 0..n-1 by key (of `bits` bits), ties by index: LSD
// radix sort in 12-bit digits, a few times faster than std::sort here.
std::vector<int> radix_sorted(const std::vector<uint64_t>& keys, int bits) {
  constexpr int kDigit = 12;
  const size_t n = keys.size();
  std::vector<int> order(n), next(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::vector<size_t> start(size_t{1} << kDigit);
  for (int shift = 0; shift < bits; shift += kDigit) {
    std::fill(start.begin(), start.end(), 0);
    auto digit = [&](int i) {
      return (keys[static_cast<size_t>(i)] >> shift) & ((1u << kDigit) - 1);
    };
    for (size_t i = 0; i < n; ++i) ++start[digit(order[i])];
    size_t sum = 0;
    for (size_t& c : start) sum += std::exchange(c, sum);
    for (size_t i = 0; i < n; ++i) next[start[digit(order[i])]++] = order[i];
    order.swap(next);
  }
  return order;
}

// The same for keys below `range`, by counting: the edge and face orders
// sort three to six million keys per call at a million faces.
template <class Key>
std::vector<int> counted_by(size_t n, size_t range, const Key& key) {
  std::vector<int> start(range + 1, 0);
  std::vector<int> keys(n);
  for (size_t i = 0; i < n; ++i) {
    keys[i] = static_cast<int>(key(i));
    ++start[static_cast<size_t>(keys[i]) + 1];
  }
  for (size_t k = 0; k < range; ++k) start[k + 1] += start[k];
  std::vector<int> order(n);
  for (size_t i = 0; i < n; ++i)
    order[static_cast<size_t>(start[static_cast<size_t>(keys[i])]++)] = static_cast<int>(i);
  return order;
}

std::vector<int> inverse(const std::vector<int>& order) {
  std::vector<int> inv(order.size());
  for (size_t i = 0; i < order.size(); ++i)
    inv[static_cast<size_t>(order[i])] = static_cast<int>(i);
  return inv;
}

// values[order[i]] to position i. `stride` values per element (halfedge
// properties: two per edge).
template <class T>
void gather(std::vector<T>& values, const std::vector<int>& order, size_t stride) {
  std::vector<T> old(std::move(values));
  values.reserve(old.capacity());  // what mesh.reserve asked for
  values.resize(old.size());
  for (size_t i = 0; i < order.size(); ++i) {
    for (size_t k = 0; k < stride; ++k) {
      values[stride * i + k] = std::move(old[stride * static_cast<size_t>(order[i]) + k]);
    }
  }
}

template <class T>
bool gather_as(OpenMesh::BaseProperty* p, const std::vector<int>& order, size_t stride) {
  auto* typed = dynamic_cast<OpenMesh::PropertyT<T>*>(p);
  if (!typed) return false;
  gather(typed->data_vector(), order, stride);
  return true;
}

// Every property of one kind of element, in the new order. The types the
// remeshers use move as arrays; any other one by swaps through its virtual
// interface (correct, only slower).
void gather_properties(OpenMesh::BaseKernel::prop_iterator begin,
                       OpenMesh::BaseKernel::prop_iterator end, const std::vector<int>& order,
                       size_t stride) {
  for (auto it = begin; it != end; ++it) {
    OpenMesh::BaseProperty* p = *it;
    if (!p) continue;
    if (gather_as<Vec3>(p, order, stride) ||
        gather_as<OpenMesh::Attributes::StatusInfo>(p, order, stride) ||
        gather_as<int32_t>(p, order, stride) || gather_as<uint8_t>(p, order, stride) ||
        gather_as<float>(p, order, stride) || gather_as<double>(p, order, stride)) {
      continue;
    }
    // Position i takes the element from order[i]: follow each cycle.
    std::vector<int> at(order);            // at[i]: old index of what position i must hold
    std::vector<int> where(order.size());  // where[old]: current position of old element
    std::vector<int> holds(order.size());  // holds[pos]: old index now at pos
    for (size_t i = 0; i < order.size(); ++i) where[i] = holds[i] = static_cast<int>(i);
    for (size_t i = 0; i < order.size(); ++i) {
      const size_t j = static_cast<size_t>(where[static_cast<size_t>(at[i])]);
      if (j == i) continue;
      for (size_t k = 0; k < stride; ++k) p->swap(stride * i + k, stride * j + k);
      const int moved = holds[i];
      holds[j] = moved;
      where[static_cast<size_t>(moved)] = static_cast<int>(j);
      holds[i] = at[i];
      where[static_cast<size_t>(at[i])] = static_cast<int>(i);
    }
  }
}

}  // namespace

void reorder_spatially(TriMesh& mesh) {
  const size_t nv = mesh.n_vertices(), ne = mesh.n_edges(), nf = mesh.n_faces();
  if (nv == 0) return;
  Vec3 lo = mesh.point(VertexHandle(0)), hi = lo;
  for (const auto v : mesh.vertices()) {
    lo.minimize(mesh.point(v));
    hi.maximize(mesh.point(v));
  }
  // About one cell per vertex along the surface: finer codes only order
  // vertices within a cell, which no cache sees.
  int bits = 1;
  while (bits < 21 && (size_t{1} << (2 * bits)) < 4 * nv) ++bits;
  const double extent = (hi - lo).max();
  const double scale = extent > 0 ? double((1 << bits) - 1) / extent : 0;
  std::vector<uint64_t> codes(nv);
  for (size_t i = 0; i < nv; ++i) {
    const Vec3 q = (mesh.point(VertexHandle(static_cast<int>(i))) - lo) * scale;
    codes[i] = spread_bits_21(uint64_t(q[0])) | spread_bits_21(uint64_t(q[1])) << 1 |
               spread_bits_21(uint64_t(q[2])) << 2;
  }
  const std::vector<int> v_order = radix_sorted(codes, 3 * bits);
  const std::vector<int> new_v = inverse(v_order);
  auto lowest = [&](std::initializer_list<VertexHandle> vs) {
    int m = static_cast<int>(nv);
    for (const VertexHandle v : vs) m = std::min(m, new_v[static_cast<size_t>(v.idx())]);
    return static_cast<uint64_t>(m);
  };
  const std::vector<int> e_order = counted_by(ne, nv, [&](size_t i) {
    const HalfedgeHandle h = mesh.halfedge_handle(EdgeHandle(static_cast<int>(i)), 0);
    return lowest({mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)});
  });
  const std::vector<int> new_e = inverse(e_order);
  const std::vector<int> f_order = counted_by(nf, nv, [&](size_t i) {
    const HalfedgeHandle h = mesh.halfedge_handle(FaceHandle(static_cast<int>(i)));
    return lowest({mesh.from_vertex_handle(h), mesh.to_vertex_handle(h),
                   mesh.to_vertex_handle(mesh.next_halfedge_handle(h))});
  });
  const std::vector<int> new_f = inverse(f_order);

  // Handles inside the elements first, while every array is in its old order.
  auto map_h = [&](HalfedgeHandle h) {
    if (!h.is_valid()) return h;
    return HalfedgeHandle(2 * new_e[static_cast<size_t>(h.idx() >> 1)] + (h.idx() & 1));
  };
  for (const auto v : mesh.vertices()) mesh.set_halfedge_handle(v, map_h(mesh.halfedge_handle(v)));
  for (const auto f : mesh.faces()) mesh.set_halfedge_handle(f, map_h(mesh.halfedge_handle(f)));
  // The links last: setting one halfedge's next also sets the other's prev,
  // so both must be at their new places.
  std::vector<HalfedgeHandle> next(2 * ne);
  for (size_t i = 0; i < 2 * ne; ++i) {
    const HalfedgeHandle h(static_cast<int>(i));
    mesh.set_vertex_handle(
        h, VertexHandle(new_v[static_cast<size_t>(mesh.to_vertex_handle(h).idx())]));
    const FaceHandle f = mesh.face_handle(h);
    if (f.is_valid()) mesh.set_face_handle(h, FaceHandle(new_f[static_cast<size_t>(f.idx())]));
    next[static_cast<size_t>(map_h(h).idx())] = map_h(mesh.next_halfedge_handle(h));
  }

  // The element arrays are not properties: gather them through a copy.
  std::vector<OpenMesh::ArrayItems::Vertex> vertices(nv);
  for (size_t i = 0; i < nv; ++i) vertices[i] = mesh.vertex(VertexHandle(static_cast<int>(i)));
  for (size_t i = 0; i < nv; ++i)
    mesh.vertex(VertexHandle(static_cast<int>(i))) = vertices[static_cast<size_t>(v_order[i])];
  gather_properties(mesh.vprops_begin(), mesh.vprops_end(), v_order, 1);
  {
    std::vector<OpenMesh::ArrayItems::Edge> edges(ne);
    for (size_t i = 0; i < ne; ++i) edges[i] = mesh.edge(EdgeHandle(static_cast<int>(i)));
    for (size_t i = 0; i < ne; ++i)
      mesh.edge(EdgeHandle(static_cast<int>(i))) = edges[static_cast<size_t>(e_order[i])];
  }
  gather_properties(mesh.eprops_begin(), mesh.eprops_end(), e_order, 1);
  gather_properties(mesh.hprops_begin(), mesh.hprops_end(), e_order, 2);
  {
    std::vector<OpenMesh::ArrayItems::Face> faces(nf);
    for (size_t i = 0; i < nf; ++i) faces[i] = mesh.face(FaceHandle(static_cast<int>(i)));
    for (size_t i = 0; i < nf; ++i)
      mesh.face(FaceHandle(static_cast<int>(i))) = faces[static_cast<size_t>(f_order[i])];
  }
  gather_properties(mesh.fprops_begin(), mesh.fprops_end(), f_order, 1);
  for (size_t i = 0; i < 2 * ne; ++i) {
    mesh.set_next_halfedge_handle(HalfedgeHandle(static_cast<int>(i)), next[i]);
  }
}

}  // namespace nonobtuse
