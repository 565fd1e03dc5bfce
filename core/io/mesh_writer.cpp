#include "io/mesh_writer.h"

#include "io/gltf_write.h"
#include "io/obj_format.h"
#include "io/off_format.h"
#include "io/ply_format.h"
#include "io/stl_format.h"
#include "mesh/affine_transform.h"

#include <algorithm>

#include <stdexcept>

namespace nonobtuse {

class EncodedGeometry {
 public:
  GltfEncoding gltf;  // glb, gltf
  std::string file;   // obj, ply, off, stl: the whole file, which has no room for a report
};

namespace {

bool is_gltf(MeshFormat format) {
  return format == MeshFormat::kGlb || format == MeshFormat::kGltf;
}

// The channels of the units' attributes the simple format keeps (OBJ: TEXCOORD_0 and NORMAL,
// where every unit has them), combined like the units' meshes (out.unit_first_vertex); the
// others are named in a warning, so that none goes unsaid.
VertexAttributes simple_attributes(const std::vector<VertexAttributes>& attributes,
                                   MeshFormat format, EncodedOutput& out) {
  std::vector<std::string> names;  // every channel some unit has, in first-seen order
  for (const VertexAttributes& a : attributes) {
    for (const AttributeChannel& c : a.channels) {
      if (std::find(names.begin(), names.end(), c.name) == names.end()) names.push_back(c.name);
    }
  }
  std::vector<std::string> kept, dropped;
  for (const std::string& name : names) {
    const bool everywhere = std::all_of(attributes.begin(), attributes.end(),
                                        [&](const VertexAttributes& a) { return a.find(name); });
    const bool has_place = format == MeshFormat::kObj && (name == "TEXCOORD_0" || name == "NORMAL");
    (everywhere && has_place ? kept : dropped).push_back(name);
  }
  std::vector<std::string> said;  // morph targets' channels (morph:<t>:<semantic>) said once
  for (const std::string& name : dropped) {
    const std::string what = name.starts_with("morph:") ? "morph targets" : name;
    if (std::find(said.begin(), said.end(), what) == said.end()) said.push_back(what);
  }
  if (!said.empty()) {
    std::string w = std::string("the ") + to_string(format) + " output does not keep ";
    for (size_t i = 0; i < said.size(); ++i) w += (i ? ", " : "") + said[i];
    out.warnings.push_back(w +
                           " (OBJ keeps TEXCOORD_0 and NORMAL where every part has them; glTF "
                           "keeps every attribute)");
  }
  VertexAttributes combined;
  if (kept.empty()) return combined;
  for (const std::string& name : kept) {
    const AttributeChannel& c = *attributes[0].find(name);
    combined.channels.push_back({name, c.components, c.component_type, c.normalized, {}});
  }
  for (size_t u = 0; u < attributes.size(); ++u) {
    const VertexAttributes& a = attributes[u];
    const uint32_t first_position = static_cast<uint32_t>(out.unit_first_vertex[u]);
    const uint32_t first = static_cast<uint32_t>(combined.size());
    for (uint32_t p : a.position_of) combined.position_of.push_back(first_position + p);
    for (const Triangle& t : a.corners)
      combined.corners.push_back({first + t[0], first + t[1], first + t[2]});
    for (AttributeChannel& c : combined.channels) {
      const std::vector<double>& values = a.find(c.name)->values;
      c.values.insert(c.values.end(), values.begin(), values.end());
    }
  }
  return combined;
}

// The simple formats write the combined mesh as it is, so encoding them is writing them.
void encode_simple(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                   const std::vector<VertexAttributes>& attributes, const WriteOptions& options,
                   std::string& file, EncodedOutput& out) {
  for (const TriangleMesh& mesh : outputs) {
    out.unit_first_vertex.push_back(out.decoded.positions.size());
    append(out.decoded, mesh);
  }
  if (source.gltf) {
    out.warnings.push_back(std::string("the ") + to_string(options.format) +
                           " output keeps only the geometry: scenes, nodes, materials and extras "
                           "of the glTF input are not written");
  }
  if (options.draco) out.warnings.push_back("--draco applies to glTF output only; ignored");
  const VertexAttributes kept = simple_attributes(attributes, options.format, out);
  switch (options.format) {
    case MeshFormat::kObj:
      file = write_obj(out.decoded, kept);
      break;
    case MeshFormat::kPly:
      file = write_ply(out.decoded);
      break;
    case MeshFormat::kOff:
      file = write_off(out.decoded);
      break;
    case MeshFormat::kStl:
      file = write_stl(out.decoded);
      for (Vec3& p : out.decoded.positions) {
        // Through a volatile: g++ 12.2's SLP vectorizer folds a plain (double)(float) round
        // trip of adjacent coordinates into a no-op (-O2 and up), leaving p unrounded.
        for (int c = 0; c < 3; ++c) {
          volatile float f = static_cast<float>(p[c]);
          p[c] = f;
        }
      }
      break;
    default:
      throw std::invalid_argument("write_mesh: cannot write this format");
  }
}

// The outputs in their units' own spaces, or null when every unit is in its own space already.
std::unique_ptr<std::vector<TriangleMesh>> in_own_spaces(const MeshDocument& source,
                                                         const std::vector<TriangleMesh>& outputs) {
  const auto moved = [](const MeshUnit& u) { return u.to_world.has_value(); };
  if (std::none_of(source.units.begin(), source.units.end(), moved)) return nullptr;
  auto own = std::make_unique<std::vector<TriangleMesh>>(outputs);
  for (size_t i = 0; i < outputs.size(); ++i) {
    const MeshUnit& unit = source.units[i];
    if (unit.to_world) (*own)[i] = transformed(outputs[i], unit.to_world->inverse());
  }
  return own;
}

// What a reader of the file sees, in the spaces the outputs were given in.
void decoded_to_world(const MeshDocument& source, EncodedOutput& out) {
  for (size_t i = 0; i < source.units.size(); ++i) {
    if (!source.units[i].to_world) continue;
    const size_t end = i + 1 < out.unit_first_vertex.size() ? out.unit_first_vertex[i + 1]
                                                            : out.decoded.positions.size();
    transform_positions(out.decoded.positions, out.unit_first_vertex[i], end,
                        *source.units[i].to_world);
  }
}

// encode_output into a geometry the caller owns (write_mesh moves the simple formats' file out).
EncodedOutput encode(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                     const WriteOptions& options, const std::vector<VertexAttributes>& attributes,
                     EncodedGeometry& geometry) {
  if (outputs.size() != source.units.size()) {
    throw std::invalid_argument("write_mesh: one output mesh per input unit is required");
  }
  if (!attributes.empty() && attributes.size() != outputs.size()) {
    throw std::invalid_argument("write_mesh: attributes, when given, are one per output mesh");
  }
  if (options.draco && (options.draco_position_bits < 1 || options.draco_position_bits > 30)) {
    throw std::invalid_argument("Draco position quantisation must be 1..30 bits");
  }
  EncodedOutput out;
  out.options = options;
  out.options.report_json.clear();
  const auto own = in_own_spaces(source, outputs);
  const std::vector<TriangleMesh>& stored = own ? *own : outputs;
  if (is_gltf(options.format)) {
    encode_gltf(source, stored, attributes, options, geometry.gltf, out);
  } else {
    encode_simple(source, stored, attributes, options, geometry.file, out);
  }
  if (own) decoded_to_world(source, out);
  return out;
}

}  // namespace

EncodedOutput encode_output(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                            const WriteOptions& options,
                            const std::vector<VertexAttributes>& attributes) {
  auto geometry = std::make_shared<EncodedGeometry>();
  EncodedOutput out = encode(source, outputs, options, attributes, *geometry);
  out.geometry = std::move(geometry);
  return out;
}

std::string assemble_output(const MeshDocument& source, const EncodedOutput& encoded,
                            std::string_view report_json) {
  if (!is_gltf(encoded.options.format)) return encoded.geometry->file;
  return assemble_gltf(source, encoded.geometry->gltf, encoded.options.format, report_json);
}

WriteResult write_mesh(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                       const WriteOptions& options,
                       const std::vector<VertexAttributes>& attributes) {
  EncodedGeometry geometry;
  EncodedOutput encoded = encode(source, outputs, options, attributes, geometry);
  WriteResult result;
  result.bytes = is_gltf(options.format)
                     ? assemble_gltf(source, geometry.gltf, options.format, options.report_json)
                     : std::move(geometry.file);
  result.warnings = std::move(encoded.warnings);
  result.decoded = std::move(encoded.decoded);
  result.max_position_shift = encoded.max_position_shift;
  return result;
}

}  // namespace nonobtuse
