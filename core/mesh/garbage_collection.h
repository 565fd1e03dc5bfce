// Garbage collection of a halfedge mesh with the result of OpenMesh's
// garbage_collection(): every live element ends at the index OpenMesh would
// give it (the last live elements fill the first holes), so code that works
// in handle order does exactly the same afterwards.
#pragma once

#include "mesh/openmesh_convert.h"

namespace nonobtuse {

// Removes the elements marked deleted. OpenMesh remaps every handle of the
// mesh through full-size tables, in an order that is random in memory; only
// elements that moved (from past the new end) need a new handle, so this
// remaps in one sequential pass with a small table of the moved ones.
// \pre vertex, edge and face status (request_*_status).
void collect_garbage(TriMesh& mesh);

}  // namespace nonobtuse
