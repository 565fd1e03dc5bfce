// TriangleMesh <-> OpenMesh halfedge mesh with double-precision points, for
// the stages that need adjacency (remeshing, feature detection).
#pragma once

#include "mesh/triangle_mesh.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstddef>
#include <string>
#include <vector>

namespace nonobtuse {

struct MeshTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

struct ConversionReport {
  size_t unreferenced_vertices = 0;  // positions used by no face: dropped
  size_t repeated_index_faces = 0;   // faces like (a, a, b): no area, no valid edges: dropped
};

// Builds the halfedge mesh of `mesh`. Vertices keep their relative order (the
// i-th referenced position becomes vertex i) and faces keep theirs, minus the
// dropped ones above. Zero-area faces with three distinct vertices are kept.
// Throws InputError (kUnsupported), naming the first offending element, when the
// mesh is not an oriented 2-manifold with boundary, which OpenMesh cannot
// represent: an edge with more than two faces, two faces traversing an edge
// the same way (inconsistent orientation or a duplicated face), or a vertex
// whose faces form more than one fan (bow-tie).
// \pre every index < mesh.positions.size() (asserted).
TriMesh to_openmesh(const TriangleMesh& mesh, ConversionReport* report = nullptr);

// What the conversion dropped, as warnings for a method's report (none if nothing).
void append_warnings(const ConversionReport& report, std::vector<std::string>& warnings);

// Indexed copy of `mesh`: live vertices in handle order, live faces in handle
// order. Deleted elements are skipped, so garbage collection is not required.
TriangleMesh from_openmesh(const TriMesh& mesh);

// The same triangles with the same vertex indices: every vertex, a deleted
// one too (unreferenced), and the faces not deleted, in order, whose handles
// `faces` receives. For code that maps results back onto `mesh`.
TriangleMesh from_openmesh_keeping_indices(const TriMesh& mesh,
                                           std::vector<OpenMesh::FaceHandle>* faces = nullptr);

}  // namespace nonobtuse
