// The sector a face's corner lies in (internal to local_remeshing.cpp): what
// decides whether a small angle there is the input's doing. A corner between
// two lines the output keeps (boundary edges, and creases, which keep the
// input's sharp features) at less than θmin stays below θmin whatever fills
// it; anywhere else the repairs could have done better.
#pragma once

#include "mesh/openmesh_convert.h"

namespace nonobtuse::local {

// Degrees: the sum of the corners at h's from-vertex of the faces around it,
// starting at h's face and going both ways until a boundary edge or a crease
// (faces whose normals differ by more than feature_angle_deg); 360 where it
// comes round without meeting one. \pre h is not a boundary halfedge.
double sector_angle_deg(const TriMesh& mesh, OpenMesh::HalfedgeHandle h, double feature_angle_deg);

}  // namespace nonobtuse::local
